from __future__ import annotations
__all__ = ["CageRegion", "cage_region"]
class CageRegion: ...
def cage_region(*a, **k): raise NotImplementedError
