"""Analysis fields: gradients, the tensor edge field, diffusion, design elements
(:mod:`painter.fields.design`) and line integral convolution previews."""

from .diffusion import diffuse
from .gradients import blur, edge_tensor, luminance, sobel_gradients
from .lic import field_preview, line_integral_convolution
from .tensor import EdgeField, edge_field

__all__ = ['luminance', 'blur', 'sobel_gradients', 'edge_tensor', 'diffuse', 'EdgeField', 'edge_field', 'field_preview', 'line_integral_convolution']
