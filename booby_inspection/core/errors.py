"""Errors for bad user input: each carries a one-line message fit for a CLI or a log line."""


class BoobyInputError(Exception):
    """Base class: input the user can fix (a file, a parameter, a config value)."""


class MapError(BoobyInputError):
    """A map file or map parameter that cannot be used."""


class ScenarioError(BoobyInputError):
    """A defect scenario the map cannot hold, or an unknown/invalid preset."""


class ConfigError(BoobyInputError):
    """A configuration file or value that is missing or invalid."""
