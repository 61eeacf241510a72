"""Motor selection check (§6.1.3): rated torque of each motor against the worst-case requirement."""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class MotorCheck:
    """margin = rated / required (a safety factor); ok when the motor covers the requirement."""

    name: str
    required: float   # N·m
    rated: float      # N·m

    def __post_init__(self) -> None:
        if not self.required > 0:
            raise ValueError(f"{self.name}: the required torque must be > 0, got {self.required}")

    @property
    def margin(self) -> float:
        return self.rated / self.required

    @property
    def ok(self) -> bool:
        return self.rated >= self.required

    def record(self) -> dict[str, float | str | bool]:
        """The metrics entry, torques in mN·m."""
        return {"name": self.name, "required_mNm": self.required * 1e3, "rated_mNm": self.rated * 1e3,
                "margin": self.margin, "ok": self.ok}
