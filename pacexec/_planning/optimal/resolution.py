"""The grid sizes of the dynamic programme, and how to refine or coarsen them all at once."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Resolution"]


@dataclass(frozen=True, slots=True)
class Resolution:
    """Grid sizes of the dynamic programme (see the module docstring for their roles)."""

    n_u: int = 97
    """Nodes of the normalised posterior mean u = (mu - W) / sigma on [-k, k]."""
    n_precision: int = 8
    """Posterior-precision nodes per grid index (exact where the reachable set is this small)."""
    n_quad: int = 24
    """Gauss-Legendre points of the integral over the unknown outcome's measurements."""
    max_looks: int = 4
    """Reach of the precision grid when re-observing: at grid index j it covers every precision
    up to P_b + max_looks * (sum of 1/s_l^2 over l <= j), i.e. ``max_looks`` looks at every
    point up to x_j; a look in place that would go beyond is not offered."""

    def __post_init__(self) -> None:
        if self.n_u < 3 or self.n_precision < 2 or self.n_quad < 2 or self.max_looks < 1:
            raise ValueError(
                "Resolution needs n_u >= 3, n_precision >= 2, n_quad >= 2 and max_looks >= 1; "
                f"got n_u={self.n_u}, n_precision={self.n_precision}, n_quad={self.n_quad}, "
                f"max_looks={self.max_looks}"
            )

    def scaled(self, factor: float) -> Resolution:
        """This resolution with every grid refined (factor > 1) or coarsened (< 1) by ``factor``.

        Node spacings scale by 1/factor: ``n_u - 1`` and ``n_precision - 1`` intervals and
        ``n_quad`` points scale by ``factor`` (rounded, kept at their minimums).
        """
        if not factor > 0.0:
            raise ValueError(f"factor must be positive; got {factor}")
        return Resolution(
            n_u=max(3, round((self.n_u - 1) * factor) + 1),
            n_precision=max(2, round((self.n_precision - 1) * factor) + 1),
            n_quad=max(2, round(self.n_quad * factor)),
            max_looks=max(1, round(self.max_looks * factor)),
        )

    def to_dict(self) -> dict[str, int]:
        """The four sizes by name."""
        return {
            "n_u": self.n_u,
            "n_precision": self.n_precision,
            "n_quad": self.n_quad,
            "max_looks": self.max_looks,
        }
