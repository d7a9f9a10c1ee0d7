"""The one exception type users see."""


class PartmorphError(Exception):
    """A problem with the user's input: the message names the file, shape or key."""
