"""A set of attribute replacements installed and removed together: how :mod:`picker.blas` and :mod:`picker.vml`
route torch's functions in a job of a determinism class (picker/reproducibility.py)."""

from __future__ import annotations

import torch


class Patches:
    """``(module, attribute, replacement)`` triples; :attr:`original` maps ``name`` (``Tensor.name`` for a tensor
    method) to what was there before :meth:`install`, so a replacement can fall back to it."""

    def __init__(self, patches: tuple[tuple[object, str, object], ...]):
        self.patches = patches
        self.original: dict[str, object] = {}

    @staticmethod
    def key(module: object, name: str) -> str:
        return f"Tensor.{name}" if module is torch.Tensor else name

    def install(self) -> bool:
        """Put every replacement in place (idempotent); True if this call installed them."""
        if self.original:
            return False
        for module, name, replacement in self.patches:
            self.original[self.key(module, name)] = getattr(module, name)
            setattr(module, name, replacement)
        return True

    def uninstall(self) -> None:
        """Undo :meth:`install` (tests)."""
        for module, name, _ in self.patches:
            if self.key(module, name) in self.original:
                setattr(module, name, self.original.pop(self.key(module, name)))

    def installed(self) -> bool:
        return bool(self.original)
