"""Interactive genetic search sessions ("evolutions")."""
