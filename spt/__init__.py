"""spt: a re-executable reproduction of *Differentiable Spatial Planning using Transformers*."""
__version__ = "0.1.0"
