"""Is a capture's orientation evidence ambiguous? A sign the object's own shape argues against is rejected.

A near-symmetric lying object (a pen, a cap, a marker, a lying bottle) takes its x-axis
sign from its shape (the thin end, the open end: :func:`.pose.end_cue`) where that cue is
strong against its own standard error; otherwise from the demo's estimate (the reference)
or a canonical rule. Where the capture's cue, too weak or too noisy to decide, still points
the other way by ``PerceptionConfig.sign_sigmas`` standard errors, the chosen sign may be
a flip: the capture is rejected (``perceive / ambiguous-orientation``) rather than
synthesized with a flipped axis. So it is where an end of the object is hidden
(``axis_hidden``: an occluder cuts it) and the visible end neither decides (a thin end in
view) nor lies level with the middle (the thin end hidden): nothing checks the sign taken
from the demo.
"""

from __future__ import annotations

from collections.abc import Mapping

from .config import DEFAULT_CONFIG, PerceptionConfig
from .spec import ObjectEstimate


def ambiguous_orientation(estimates: Mapping[str, ObjectEstimate], config: PerceptionConfig | None = None) -> str | None:
    """Why an object's x-axis sign in ``estimates`` (name -> :class:`~.spec.ObjectEstimate`)
    cannot be trusted, or None: a sign not read from the object itself
    (``axis_confident`` False) that its own cue opposes by at least ``config.sign_sigmas``
    standard errors (``axis_support``), or one taken from the demo where an end of the
    object that would show its cue is hidden (``axis_hidden``)."""
    sigmas = (config or DEFAULT_CONFIG).sign_sigmas
    for name, e in estimates.items():
        if not e.axis_confident and e.axis_hidden:
            return (f"object '{name}': an end of it is hidden and its visible end's cue "
                    f"({e.axis_support:.1f} standard errors) is too weak to decide the axis sign; "
                    f"expected a visible end thinner than the middle by at least {sigmas:g} standard "
                    "errors, one level with it, or both ends in view")
        if not e.axis_confident and e.axis_support <= -sigmas:
            return (f"object '{name}': its shape argues against the axis sign taken from the demo "
                    f"({-e.axis_support:.1f} standard errors of its end cue, too weak to decide); "
                    f"expected a cue of at least {sigmas:g} standard errors for one sign, or none against it")
    return None
