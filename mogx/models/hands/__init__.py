"""The hands mogx can mount, by name: each a `mogx.models.hand.Hand` (its model, fingers, palm,
opposition and sensors). Each loads only when asked for; the Shadow hand's and the Robotiq's model
files are vendored (their assets folders, with licences), so none needs an extra today: a hand whose
model came from a package extra would name the extra that installs it."""

import importlib

from mogx.models.hand import Hand

DEFAULT = "barrett"
# name -> (module, attribute, the pip extra its model needs or None)
_WHERE = {
    "barrett": ("mogx.models.hands.barrett", "BARRETT", None),
    "shadow": ("mogx.models.hands.shadow", "SHADOW", None),
    "robotiq3f": ("mogx.models.hands.robotiq3f", "ROBOTIQ3F", None),
}
NAMES = tuple(_WHERE)


class UnknownHand(ValueError):
    pass


def hand(name: str | Hand = DEFAULT) -> Hand:
    """The hand of that name (a Hand is returned as it is); ValueError naming the valid ones."""
    if isinstance(name, Hand):
        return name
    if name not in _WHERE:
        raise UnknownHand(f"unknown hand {name!r}; valid: {', '.join(NAMES)}")
    module, attribute, extra = _WHERE[name]
    try:
        return getattr(importlib.import_module(module), attribute)
    except ModuleNotFoundError as error:
        if extra is None:  # its model's files are in mogx: a missing module is mogx's own dependency
            raise
        raise UnknownHand(f"hand {name!r} needs the package {error.name!r}: pip install -e '.[{extra}]'") from error
