"""PyTorch, imported with an install hint when it is missing (training only)."""

from __future__ import annotations

try:
    import torch
except ImportError as exc:  # pragma: no cover - depends on the environment
    raise ImportError(
        "training needs PyTorch, which enhancing does not: pip install 'clearwater[train]' (or `make train`)"
    ) from exc

__all__ = ["torch"]
