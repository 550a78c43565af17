"""Open a Zenoh session from the ``bus`` config, as the runtime or as a tool.

- runtime: ``mode`` (peer by default), ``listen`` endpoints, ``connect`` endpoints, multicast
  scouting off unless enabled; or the JSON5 file in ``zenoh_config`` (access control, TLS).
  When a listen endpoint is already taken (a Zenoh router on 7447, as a user's machine often
  has), the runtime connects to it as a client instead of listening, with a warning: tools that connect
  there reach the runtime through it.
- tool (``hlrobot echo/record/estop``, tests): same mode, no listening, and it connects to
  ``connect`` plus, in peer mode, the runtime's listen endpoints (read from the JSON5 file when
  the runtime uses one; ``0.0.0.0`` becomes ``127.0.0.1``). A tool may bring its own JSON5
  file (its credentials), which then replaces all of that.

Authentication (``bus.auth: usrpwd``, the default; not applied when a JSON5 file is given, which
then says everything): the runtime in peer mode accepts only peers that log in with the logins
in the credentials folder (hlrobot/bus/credentials.py; created on first use) and applies the
access control of hlrobot/bus/access.py; in client mode it logs in to the router as ``runtime``
(access control then belongs on the router). Tools log in as ``operator`` (estop, rearm, goals,
modes) or ``monitor`` (echo, record), or not at all (``login=None``, ``--anonymous``: an endpoint
that does not authenticate, such as a plain router; a login cannot connect there). A runtime that could not listen and joined someone else's
endpoint refuses every request on cmd/** there: those peers cannot be authenticated.

Relative file paths inside a JSON5 file (``transport/auth/usrpwd/dictionary_file``, TLS
certificates and keys) are resolved against the JSON5 file's folder, so the examples in
configs/zenoh/ work from any working directory.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path
from typing import Literal

import zenoh

from hlrobot.bus import access, credentials
from hlrobot.config.bus import BusConfig

Role = Literal["runtime", "tool"]
Login = Literal["operator", "monitor"]
log = logging.getLogger("hlrobot.bus")

#: config keys holding file paths that are resolved relative to the JSON5 file
_PATH_KEYS = (
    "transport/auth/usrpwd/dictionary_file",
    "transport/link/tls/root_ca_certificate",
    "transport/link/tls/listen_private_key",
    "transport/link/tls/listen_certificate",
    "transport/link/tls/connect_private_key",
    "transport/link/tls/connect_certificate",
)


class BusConfigError(ValueError):
    """A Zenoh config that cannot be loaded; names the file and the problem."""


def load_json5(path: Path) -> zenoh.Config:
    """A Zenoh config from a JSON5 file, its relative paths resolved against the file's folder."""
    p = Path(path)
    if not p.is_file():
        raise BusConfigError(f"{p}: Zenoh config file not found")
    try:
        conf = zenoh.Config.from_file(str(p))
    except Exception as exc:  # zenoh raises ZError with its parser's message
        raise BusConfigError(f"{p}: not a valid Zenoh config: {exc}") from None
    for key in _PATH_KEYS:
        value = get_value(conf, key)
        if isinstance(value, str) and value and not Path(value).is_absolute():
            conf.insert_json5(key, json.dumps(str((p.parent / value).resolve())))
    return conf


def get_value(conf: zenoh.Config, key: str):
    """The value at ``key`` (None when unset); ``Config.get_json`` returns JSON text."""
    try:
        return json.loads(conf.get_json(key))
    except Exception:
        return None


def runtime_listen_endpoints(cfg: BusConfig) -> list[str]:
    """Where the runtime listens (from its JSON5 file if it has one), as a tool can reach it."""
    eps = cfg.listen
    if cfg.zenoh_config is not None:
        got = get_value(load_json5(cfg.zenoh_config), "listen/endpoints")
        eps = got if isinstance(got, list) else []
    return [e.replace("/0.0.0.0:", "/127.0.0.1:").replace("/[::]:", "/[::1]:") for e in eps]


def bus_credentials(cfg: BusConfig, *, create: bool) -> credentials.Credentials:
    """The logins of this bus; ``create`` (the runtime, ``bus init``) writes them when missing,
    with tool logins that connect where the runtime listens."""
    folder = credentials.default_folder(cfg.credentials_dir)
    if not create:
        return credentials.load(folder)
    creds, created = credentials.init(folder, runtime_listen_endpoints(cfg) or list(cfg.connect))
    if created:
        log.warning("bus: created the bus logins in %s (operator.json5 may command, monitor.json5 may watch)", folder)
    return creds


def session_config(cfg: BusConfig, role: Role = "runtime", zenoh_file: Path | None = None, login: Login | None = "operator") -> zenoh.Config:
    """The :class:`zenoh.Config` for ``role`` (see the module docstring)."""
    if zenoh_file is not None:
        return load_json5(zenoh_file)
    if role == "runtime" and cfg.zenoh_config is not None:
        return load_json5(cfg.zenoh_config)
    conf = zenoh.Config()
    conf.insert_json5("mode", json.dumps(cfg.mode))
    conf.insert_json5("scouting/multicast/enabled", json.dumps(cfg.multicast_scouting))
    if role == "runtime":
        connect = list(cfg.connect)
        listen = list(cfg.listen) if cfg.mode == "peer" else []
    else:
        connect = list(cfg.connect) + ([e for e in runtime_listen_endpoints(cfg) if e not in cfg.connect] if cfg.mode == "peer" else [])
        listen = []
    conf.insert_json5("connect/endpoints", json.dumps(connect))
    conf.insert_json5("listen/endpoints", json.dumps(listen))
    if cfg.auth == "usrpwd" and not (role == "tool" and login is None):
        _add_auth(conf, cfg, role, login)
    return conf


def _add_auth(conf: zenoh.Config, cfg: BusConfig, role: Role, login: Login) -> None:
    if role == "tool":
        creds = bus_credentials(cfg, create=False)
        conf.insert_json5("transport/auth/usrpwd", json.dumps({"user": login, "password": creds.passwords[login]}))
        return
    creds = bus_credentials(cfg, create=True)
    usrpwd = {"user": "runtime", "password": creds.passwords["runtime"]}
    if cfg.mode == "peer":
        usrpwd["dictionary_file"] = str(creds.dictionary_file)
        conf.insert_json5("access_control", json.dumps(access.runtime_access_control(cfg.key_prefix)))
    conf.insert_json5("transport/auth/usrpwd", json.dumps(usrpwd))


def open_session(cfg: BusConfig, role: Role = "runtime", zenoh_file: Path | None = None, login: Login | None = "operator") -> zenoh.Session:
    """Open the session; errors name the endpoints or file that failed."""
    try:
        conf = session_config(cfg, role, zenoh_file, login)
    except credentials.CredentialsError as exc:
        raise BusConfigError(str(exc)) from None
    try:
        return zenoh.open(conf)
    except Exception as exc:
        taken = "address already in use" in str(exc).lower()
        if taken and role == "runtime" and zenoh_file is None and cfg.zenoh_config is None and cfg.mode == "peer" and cfg.listen:
            return _connect_instead_of_listening(cfg, exc)
        where = zenoh_file or (cfg.zenoh_config if role == "runtime" else None)
        what = f"config file {where}" if where else f"mode {cfg.mode}, listen {cfg.listen}, connect {cfg.connect}"
        raise BusConfigError(f"cannot open the Zenoh session as {role} ({what}): {exc}") from None


def _connect_instead_of_listening(cfg: BusConfig, listen_error: Exception) -> zenoh.Session:
    """Peer runtime whose listen endpoint is taken: connect to whoever holds it (a router, another
    peer) rather than fail; what is published still reaches tools connected there."""
    endpoints = [e for e in runtime_listen_endpoints(cfg) if e not in cfg.connect]
    conf = zenoh.Config()
    # as a client: a router routes between its clients and peers (between two peers it may not,
    # expecting them to connect to each other)
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("scouting/multicast/enabled", json.dumps(cfg.multicast_scouting))
    conf.insert_json5("connect/endpoints", json.dumps(list(cfg.connect) + endpoints))
    if cfg.auth == "usrpwd":
        conf.insert_json5("access_control", json.dumps(access.refuse_commands(cfg.key_prefix)))
    try:
        session = zenoh.open(conf)
    except Exception as exc:
        raise BusConfigError(
            f"cannot open the Zenoh session as runtime: listen {cfg.listen} is taken ({listen_error}) and connecting there failed too: {exc}"
        ) from None
    log.warning("bus: %s is already taken (a Zenoh router or another runtime); connected to it as a client instead of listening", ", ".join(cfg.listen))
    if cfg.auth == "usrpwd":
        log.warning("bus: peers there cannot be authenticated, so requests on cmd/** (estop, rearm, goals, mode) are refused; "
                    "give bus.listen a free port to command this runtime over the bus (tools watch it there with --anonymous)")
    return session
