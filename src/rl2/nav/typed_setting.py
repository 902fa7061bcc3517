"""A setting's value given on a command line (a YAML scalar) as the type of its default: the one
check the benchmark's --*-set flags and the oracle's overrides share."""


def typed(name: str, value, default):
    """value as the type of the setting's default: a bool wants true / false, an int an integer,
    a float any number. Raises ValueError naming the setting."""
    if isinstance(default, bool):
        if not isinstance(value, bool):
            raise ValueError(f"{name} must be true or false, got {value!r}")
        return value
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise ValueError(f"{name} must be a number, got {value!r}")
    if isinstance(default, int):
        if value != int(value):
            raise ValueError(f"{name} must be an integer, got {value!r}")
        return int(value)
    return float(value)
