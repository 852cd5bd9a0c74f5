"""Read a YAML file with a one-line, user-facing error for every way it can fail."""

import os
from typing import Any, Type, Union

import yaml

from .errors import BoobyInputError


def read_yaml(path: Union[str, 'os.PathLike[str]'], error: Type[BoobyInputError],
              what: str) -> Any:
    """
    Return the parsed content of YAML file ``path`` (blocks on file I/O).

    :param error: the BoobyInputError subclass to raise.
    :param what: how the message names the file, e.g. ``'map YAML'``.
    :raises error: when the file is missing or unreadable or is not valid YAML.
    """
    try:
        with open(path, encoding='utf-8') as f:
            return yaml.safe_load(f)
    except FileNotFoundError:
        raise error(f'{what} not found: {path}') from None
    except UnicodeDecodeError as exc:
        raise error(f'{what} {path} is not UTF-8 text (byte {exc.start}): a YAML file is '
                    'expected here') from None
    except RecursionError:
        raise error(f'cannot read {what} {path}: nested too deeply') from None
    except (OSError, yaml.YAMLError) as exc:
        reason = ' '.join(str(exc).split()) or type(exc).__name__
        raise error(f'cannot read {what} {path}: {reason}') from None
