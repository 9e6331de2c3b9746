"""Values that copies of a Drake Context share instead of deep-copying.

pydrake stores a Python object in abstract state (or a subscriber's message, or an abstract output)
as `Value[object]`, and every Clone / copy of it calls `copy.deepcopy`.  A 1 kHz loop with a few
such values pays hundreds of microseconds per step for copies nobody needs: the objects here are
never mutated after creation (an update stores a new one), so sharing them is safe.
"""


def _same(self, *args):
    return self


class Shared:
    """An immutable-by-convention holder: copying it (copy / deepcopy) returns itself.

    Store it in abstract state as `AbstractValue.Make(Shared(value))`; to change the value, set a
    new `Shared`, never mutate `value` in place.
    """

    __slots__ = ("value",)

    def __init__(self, value=None):
        self.value = value

    __copy__ = _same
    __deepcopy__ = _same

    def __repr__(self):
        return f"Shared({self.value!r})"


_cache: dict = {}


def shared_copies(cls):
    """A subclass of `cls` whose instances copy (copy / deepcopy) as themselves.

    For message classes carried by LcmSubscriberSystem / LcmPublisherSystem or abstract outputs
    (e.g. `shared_copies(GuardedLowState)`): received messages are never modified, so Drake's
    copies may share them.  An explicit `.copy()` method, if the class has one, still copies.
    """
    if cls not in _cache:
        body = {"__copy__": _same, "__deepcopy__": _same, "__module__": cls.__module__,
                "__doc__": f"{cls.__name__} whose Drake copies share the instance (shared_copies)."}
        if hasattr(cls, "__slots__"):
            body["__slots__"] = ()
        _cache[cls] = type(f"Shared{cls.__name__}", (cls,), body)
    return _cache[cls]
