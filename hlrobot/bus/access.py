"""Who may do what on the runtime's session: the Zenoh access-control block of the default bus.

Everything is denied unless allowed here. Any logged-in peer may subscribe to (and query) the
robot's keys and receives what the runtime publishes; only the user ``operator`` may put on ``<prefix>/*/cmd/**`` (e-stop, re-arm, goals, mode). A monitor's
requests are therefore dropped by Zenoh before the runtime sees them. On a router the same block
lets the ``runtime`` login publish the telemetry through it (``telemetry-in``). The same block is spelled
out in configs/zenoh/acl_example.json5 (a test keeps the two equal).
"""

from __future__ import annotations

OPERATORS = ("operator",)


def runtime_access_control(prefix: str = "hlrobot") -> dict:
    everything = [f"{prefix}/**"]
    return {
        "enabled": True,
        "default_permission": "deny",
        "rules": [
            {
                "id": "observe",
                "permission": "allow",
                "flows": ["ingress", "egress"],
                "messages": ["declare_subscriber", "declare_queryable", "query", "reply",
                             "declare_liveliness_subscriber", "liveliness_query"],
                "key_exprs": everything,
            },
            {
                "id": "telemetry-out",
                "permission": "allow",
                "flows": ["egress"],
                "messages": ["put", "delete", "liveliness_token"],
                "key_exprs": everything,
            },
            {
                # on a router: only the runtime's login may publish the robot's telemetry through it
                "id": "telemetry-in",
                "permission": "allow",
                "flows": ["ingress"],
                "messages": ["put", "delete", "liveliness_token"],
                "key_exprs": everything,
            },
            {
                "id": "command",
                "permission": "allow",
                "flows": ["ingress"],
                "messages": ["put"],
                "key_exprs": [f"{prefix}/*/cmd/**"],
            },
        ],
        "subjects": [
            {"id": "anyone"},  # no field: every peer that logged in
            {"id": "runtime", "usernames": ["runtime"]},
            {"id": "operators", "usernames": list(OPERATORS)},
        ],
        "policies": [
            {"rules": ["observe", "telemetry-out"], "subjects": ["anyone"]},
            {"rules": ["telemetry-in"], "subjects": ["runtime"]},
            {"rules": ["command"], "subjects": ["operators"]},
        ],
    }


def refuse_commands(prefix: str = "hlrobot") -> dict:
    """For a runtime that could not listen and joined someone else's endpoint: there, peers cannot
    be authenticated, so every request on cmd/** is dropped (telemetry still flows)."""
    return {
        "enabled": True,
        "default_permission": "allow",
        "rules": [{"id": "no-commands", "permission": "deny", "flows": ["ingress"], "messages": ["put", "delete"],
                   "key_exprs": [f"{prefix}/*/cmd/**"]}],
        "subjects": [{"id": "anyone"}],
        "policies": [{"rules": ["no-commands"], "subjects": ["anyone"]}],
    }
