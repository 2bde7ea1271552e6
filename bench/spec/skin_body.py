"""The human skin of Wang and Li's contact experiments: a mass-spring-damper body the tool presses on.

Wang and Li (2010) eq. 1: M_k x'' + D_k x' + K_k x + F_s = F_e, with F_e the force of the end-effector on
the skin and F_s the person's own external force (0 here: the person holds still). In the world the skin is
a box of mass M_k on a vertical prismatic joint; every physics step its joint gets -K_k x - D_k x' plus its
own weight (the tissue below carries it, so x = 0 is the unloaded surface). The tool's collision sphere
touches the box; PyBullet's contact solves the rigid contact, the skin's compliance is the joint's.

Parameters (section VI-C): soft skin (forearm) M_k = 0.1 kg, "D k = ;K k = "; hard skin (back of the hand)
M_k = 0.3 kg, "D k = 11;K k = 13". Our copy of the paper drops the digits 0, 2, 4, 5 and 6 (and keeps 1, 3, 7,
8, 9 and the decimal point: "RS-3" is RS-232, "3.mm" is 3.4 mm). So a candidate value is any number whose
surviving digits read as printed: soft D_k and K_k are made of dropped digits only (20, 40, 50, 60, 200, 400,
600, ...: no 8, so not 800), hard D_k reads "11" (11, 110, 115, 1100, ...) and K_k "13" (13, 130, 135, 1300,
...). CHOSEN among them (docs/wangli.md lists the rule and the candidates): soft D_k = 40 N s/m, K_k = 600 N/m;
hard D_k = 110 N s/m, K_k = 1300 N/m: hard stiffer than soft (5 N indents soft skin 8.3 mm, hard 3.8 mm, the
order of in-vivo indentation of forearm and hand-back soft tissue under a fingertip). The claims variant
`wangli-skin-alt` runs the other consistent pair soft 20 / 400, hard 115 / 1350.

Fig. 2's contacts: the surface under the tip is `flat`, `convex` or `concave` with a radius, and its material
`skin` (the mass-spring-damper above) or `rigid` (a hard object: a stiff body that does not indent; the patch
is then the pad's own Hertz contact, bench.sensors.pad).
"""

from __future__ import annotations

from typing import Literal

from pydantic import Field, model_validator

from bench.util.constants import GRAVITY_M_S2
from bench.util.strict import StrictModel


class SkinBody(StrictModel):
    """One skin patch: eq. 1's mass, damping and stiffness, its size and its friction with the pad. `preset: soft`
    takes a preset's fields for those not given (so that a model variant of the preset reaches it too)."""

    preset: Literal["soft", "hard"] | None = Field(None, description="a preset whose fields fill those not given")
    mass_kg: float = Field(gt=0, le=10, description="M_k of eq. 1")
    damping_ns_m: float = Field(ge=0, le=10_000, description="D_k of eq. 1")
    stiffness_n_m: float = Field(gt=0, le=1e6, description="K_k of eq. 1")
    lateral_friction: float = Field(
        0.3, ge=0, le=2, description="pad-skin friction coefficient: ASSUMPTION (dry skin on silicone ~0.3-0.6)"
    )
    surface: Literal["flat", "convex", "concave"] = Field("flat", description="the shape under the tip (Fig. 2)")
    radius_m: float | None = Field(
        None, gt=0, le=1, description="the surface's radius of curvature (convex, concave); none when flat"
    )
    material: Literal["skin", "rigid"] = Field(
        "skin", description="skin: indents as eq. 1; rigid: a hard object, the patch is the pad's own contact"
    )

    @model_validator(mode="before")
    @classmethod
    def _from_preset(cls, data: object) -> object:
        if isinstance(data, dict) and data.get("preset") is not None and data["preset"] in SKIN_PRESETS:
            base = SKIN_PRESETS[data["preset"]].model_dump(exclude={"preset"})
            return {**base, **data}
        return data

    @model_validator(mode="after")
    def _curvature(self) -> SkinBody:
        if self.surface == "flat" and self.radius_m is not None:
            raise ValueError("radius_m: a flat surface has no radius")
        if self.surface != "flat" and self.radius_m is None:
            raise ValueError(f"radius_m: a {self.surface} surface needs its radius")
        return self

    @property
    def curvature_per_m(self) -> float:
        """+1/R for a convex surface, -1/R for a concave one, 0 when flat (the sign Hertz's 1/R_eff adds)."""
        if self.radius_m is None:
            return 0.0
        return (1.0 if self.surface == "convex" else -1.0) / self.radius_m

    def indentation_m(self, force_n: float) -> float:
        """Static indentation under a normal force: F / K_k."""
        return force_n / self.stiffness_n_m


SKIN_PRESETS: dict[str, SkinBody] = {
    # M_k from Wang and Li VI-C; D_k, K_k CHOSEN (digits lost in our copy, see the module docstring).
    "soft": SkinBody(mass_kg=0.1, damping_ns_m=40.0, stiffness_n_m=600.0),
    "hard": SkinBody(mass_kg=0.3, damping_ns_m=110.0, stiffness_n_m=1300.0),
}
SkinName = Literal["soft", "hard"]
assert set(SkinName.__args__) == set(SKIN_PRESETS)

SKIN_HALF_EXTENTS_M = (0.15, 0.05, 0.02)  # a 300 x 100 mm patch of forearm, 40 mm thick (ASSUMPTION)


def resolve_skin(spec: str | dict) -> SkinBody:
    """A preset name, or a mapping of SkinBody fields (overriding nothing: all of M, D, K given)."""
    if isinstance(spec, str):
        try:
            return SKIN_PRESETS[spec]
        except KeyError:
            raise ValueError(f"unknown skin {spec!r} (accepted: {', '.join(SKIN_PRESETS)}, or a mapping)") from None
    return SkinBody.model_validate(spec)


def skin_force_n(skin: SkinBody, position_m: float, velocity_m_s: float) -> float:
    """The force on the skin body's joint: spring, damper and the weight the tissue below carries."""
    return -skin.stiffness_n_m * position_m - skin.damping_ns_m * velocity_m_s + skin.mass_kg * GRAVITY_M_S2
