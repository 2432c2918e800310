"""Scene factories shared by the perception tests."""

from bidemosyn.perception.synthetic import SceneObject

BLUE, GREEN, RED, YELLOW = (0.1, 0.3, 0.85), (0.15, 0.65, 0.2), (0.8, 0.15, 0.15), (0.85, 0.7, 0.1)


def pouring(bottle_xy=(-0.15, 0.05), mug_xy=(0.16, -0.04), mug_yaw=0.6):
    return (SceneObject("bottle", "bottle", bottle_xy, 0.0, BLUE),
            SceneObject("mug", "mug", mug_xy, mug_yaw, GREEN))


def plugpen(marker=((-0.12, -0.1), 0.4), cap=((0.12, 0.08), -0.9)):
    return (SceneObject("marker", "marker", marker[0], marker[1], RED),
            SceneObject("cap", "cap", cap[0], cap[1], YELLOW))


def boxes(peg_xy=(0.0, 0.0), socket_xy=(0.14, -0.06), gadget_xy=(-0.14, 0.08)):
    """A box peg (2 cm tall), a box socket (4.5 cm) and a 6 cm box of a category the priors
    do not know (``gadget``: the generic shape)."""
    return (SceneObject("peg", "box", peg_xy, 0.4, RED, (0.05, 0.03, 0.02)),
            SceneObject("socket", "box", socket_xy, -0.3, BLUE, (0.09, 0.07, 0.045)),
            SceneObject("gadget", "box", gadget_xy, 0.2, GREEN, (0.06, 0.045, 0.06)))
