"""Bus logins: the runtime's user/password dictionary and the tools' logins, outside the repo.

``hlrobot bus init`` (or the first runtime that needs them) writes, in the credentials folder
(``bus.credentials_dir``, else ``$HLROBOT_BUS_DIR``, else ``$XDG_CONFIG_HOME/hlrobot/bus``, else
``~/.config/hlrobot/bus``):

- ``passwords.txt`` (mode 0600): ``user:password`` per line for the users ``runtime``,
  ``operator`` and ``monitor``, random 128-bit passwords; the runtime's usrpwd dictionary;
- ``operator.json5`` (0600): a tool login that may command (``cmd/**``);
- ``monitor.json5`` (0644): a read-only login any local user may watch with;

both JSON5 files are complete Zenoh configs for generic tools (``zenoh --config FILE`` of
zenoh-cli, ``z_sub -c FILE``). Reading is strict: a malformed line, an unknown or missing user
raises :class:`CredentialsError` naming the file, the line and what is allowed.
"""

from __future__ import annotations

import json
import os
import re
import secrets
from dataclasses import dataclass
from pathlib import Path

USERS = ("runtime", "operator", "monitor")
#: tools that command log in as ``operator``; tools that only watch as ``monitor``
TOOL_USERS = ("operator", "monitor")
PASSWORDS_FILE = "passwords.txt"
MAX_FILE_BYTES = 4096
_LINE = re.compile(r"^([a-z]+):([0-9a-f]{32})$")


class CredentialsError(ValueError):
    """Bus credentials missing or malformed; names the file and what to do."""


@dataclass(frozen=True)
class Credentials:
    folder: Path
    passwords: dict[str, str]

    @property
    def dictionary_file(self) -> Path:
        return self.folder / PASSWORDS_FILE

    def tool_file(self, user: str) -> Path:
        if user not in TOOL_USERS:
            raise CredentialsError(f"no tool login {user!r}: one of {', '.join(TOOL_USERS)}")
        return self.folder / f"{user}.json5"


def default_folder(configured: str | None = None) -> Path:
    """The credentials folder: the configured one, else $HLROBOT_BUS_DIR, else XDG config."""
    if configured:
        return Path(configured).expanduser()
    env = os.environ.get("HLROBOT_BUS_DIR")
    if env:
        return Path(env).expanduser()
    base = os.environ.get("XDG_CONFIG_HOME") or str(Path.home() / ".config")
    return Path(base) / "hlrobot" / "bus"


def load(folder: Path) -> Credentials:
    """The credentials in ``folder``; CredentialsError when missing or malformed."""
    f = Path(folder) / PASSWORDS_FILE
    if not f.is_file():
        raise CredentialsError(f"no bus credentials at {f}: run `hlrobot bus init` (or start the runtime once: it creates them)")
    if f.stat().st_size > MAX_FILE_BYTES:
        raise CredentialsError(f"{f}: {f.stat().st_size} bytes, more than a credentials file holds ({MAX_FILE_BYTES}); regenerate it with `hlrobot bus init --force`")
    passwords: dict[str, str] = {}
    for n, line in enumerate(f.read_text(encoding="ascii", errors="replace").splitlines(), 1):
        if not line.strip():
            continue
        m = _LINE.match(line.strip())
        if not m or m.group(1) not in USERS:
            raise CredentialsError(f"{f}:{n}: expected 'user:password' with user one of {', '.join(USERS)} and a 32-hex-digit password; regenerate with `hlrobot bus init --force`")
        passwords[m.group(1)] = m.group(2)
    missing = [u for u in USERS if u not in passwords]
    if missing:
        raise CredentialsError(f"{f}: no password for {', '.join(missing)}; regenerate with `hlrobot bus init --force`")
    return Credentials(Path(folder), passwords)


def init(folder: Path, tool_endpoints: list[str], *, force: bool = False) -> tuple[Credentials, bool]:
    """(credentials, created): the existing ones unless ``force``, else new random passwords and
    the two tool logins, connecting to ``tool_endpoints``."""
    folder = Path(folder)
    if not force and (folder / PASSWORDS_FILE).exists():
        return load(folder), False
    folder.mkdir(parents=True, exist_ok=True)
    passwords = {u: secrets.token_hex(16) for u in USERS}
    _write(folder / PASSWORDS_FILE, "".join(f"{u}:{p}\n" for u, p in passwords.items()), 0o600)
    creds = Credentials(folder, passwords)
    write_tool_logins(creds, tool_endpoints)
    return creds, True


def write_tool_logins(creds: Credentials, endpoints: list[str]) -> None:
    for user, mode in (("operator", 0o600), ("monitor", 0o644)):
        what = "may command (cmd/**)" if user == "operator" else "may watch, not command"
        conf = {
            "mode": "peer",
            "connect": {"endpoints": list(endpoints)},
            "listen": {"endpoints": []},
            "scouting": {"multicast": {"enabled": False}},
            "transport": {"auth": {"usrpwd": {"user": user, "password": creds.passwords[user]}}},
        }
        text = f"// hlrobot bus login '{user}': {what}. Written by `hlrobot bus init`.\n" + json.dumps(conf, indent=2) + "\n"
        _write(creds.tool_file(user), text, mode)


def _write(path: Path, text: str, mode: int) -> None:
    """Write via a private temporary file, then rename: never a half-written or world-readable secret."""
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}")
    fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL, 0o600)
    try:
        with os.fdopen(fd, "w", encoding="ascii") as fh:
            fh.write(text)
        os.chmod(tmp, mode)
        os.replace(tmp, path)
    except BaseException:
        tmp.unlink(missing_ok=True)
        raise
