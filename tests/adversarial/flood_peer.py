"""A hostile bus peer (run as a process): floods ``cmd/goal`` with N goals as fast as Zenoh takes
them, then publishes one e-stop, and counts every ack it gets back.

usage: python flood_peer.py ENDPOINT N [LOGIN.json5]   ->  prints one JSON line
(LOGIN: a Zenoh config with the peer's bus login, e.g. the operator.json5 of `hlrobot bus init`):
{"sent": N, "put_s": seconds the puts took, "t_estop_ns": ..., "queued": q, "refused": r, "dropped": d, "estop_acked": bool}
"""

from __future__ import annotations

import json
import sys
import threading
import time

import zenoh


def main() -> int:
    endpoint, n = sys.argv[1], int(sys.argv[2])
    conf = zenoh.Config.from_file(sys.argv[3]) if len(sys.argv) > 3 else zenoh.Config()
    conf.insert_json5("mode", '"client"')
    conf.insert_json5("connect/endpoints", json.dumps([endpoint]))
    conf.insert_json5("scouting/multicast/enabled", "false")
    s = zenoh.open(conf)
    counts = {"queued": 0, "refused": 0, "dropped": 0, "estop_acked": False}
    lock = threading.Lock()

    def on_ack(sample: zenoh.Sample) -> None:
        body = json.loads(sample.payload.to_bytes())
        with lock:
            if body["request"] == "estop":
                counts["estop_acked"] = True
            elif body["request"] == "goal":
                detail = body["detail"]
                if body["ok"]:
                    counts["queued"] += 1
                elif "dropped" in detail:
                    counts["dropped"] += 1
                else:
                    counts["refused"] += body.get("refused", 1)

    sub = s.declare_subscriber("hlrobot/lwr/ack", on_ack)
    time.sleep(0.5)  # the subscription reaches the runtime
    goals = s.declare_publisher("hlrobot/lwr/cmd/goal")
    estop = s.declare_publisher("hlrobot/lwr/cmd/estop")
    t0 = time.monotonic()
    for i in range(n):
        goals.put(json.dumps({"v": 1, "task": "T1", "id": f"g{i}"}))
    t_estop = time.monotonic_ns()
    put_s = time.monotonic() - t0
    estop.put(json.dumps({"v": 1, "source": "flood", "t_ns": t_estop}))
    deadline = time.monotonic() + 10.0
    while time.monotonic() < deadline:
        with lock:
            if counts["estop_acked"] and counts["queued"] + counts["refused"] + counts["dropped"] >= n:
                break
        time.sleep(0.05)
    time.sleep(0.3)
    with lock:
        print(json.dumps({"sent": n, "put_s": round(put_s, 3), "t_estop_ns": t_estop, **counts}))
    sub.undeclare()
    s.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
