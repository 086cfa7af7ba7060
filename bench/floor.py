"""rclpy's own floor on this machine, measured in the run that measures the nodes.

* publish: cost of one ``Publisher.publish`` of each message type with each QoS
  profile the nodes use (quad_sim.ros.topics), one matched reader of ours in a
  second process (a publish to nobody is cheaper than the nodes' case);
* take: cost of one message through ``SingleThreadedExecutor.spin_once`` (the
  path of every subscription callback in the nodes), messages sent by a peer
  process as fast as it can;
* ping-pong: two processes, reliable, volatile, depth 10: one message out, its
  answer back, round trips per second. At 500 Hz that is lockstep's floor
  (one sample out, one command back per step): ``floor_rtf = rt_per_s / 500``.

Take and ping-pong are measured with both executors, rclpy's default
SingleThreadedExecutor (``single``: the floor the issue names, and the one
node figures are divided by) and rclpy.experimental's EventsExecutor
(``events``, what sim_node and controller_node spin with; the ping-pong's
echo peer then uses it too).

Alone: ``bash tools/with_env.sh python bench/floor.py`` -> bench/floor.json.
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
if str(HERE) not in sys.path:
    sys.path.insert(0, str(HERE))

from common import Domain  # noqa: E402


def _profiles():
    from quad_sim.ros import topics
    return {name: getattr(topics, name) for name in
            ("STREAM_PUB_QOS", "STREAM_QOS", "PLAIN_QOS", "LATCHED_QOS", "CLOCK_QOS")
            if hasattr(topics, name)}


def _types():
    from geometry_msgs.msg import PoseStamped
    from nav_msgs.msg import Odometry
    from hover_msgs.msg import Altitude, MotorSpeeds
    return {"Altitude": Altitude, "PoseStamped": PoseStamped, "Odometry": Odometry,
            "MotorSpeeds": MotorSpeeds}


# ------------------------------------------------------------------ peers
def _executor(kind: str):
    from quad_sim.ros.runner import make_executor
    return make_executor(kind)


def peer_main(role: str, topic: str, n: int, kind: str = "single") -> int:
    """The second process: 'echo' answers each ping, 'sink' reads, 'source' sends n messages."""
    import rclpy
    from hover_msgs.msg import Altitude
    from quad_sim.ros import topics as t
    rclpy.init()
    node = rclpy.create_node(f"floor_{role}")
    ex = _executor(kind)
    ex.add_node(node)
    try:
        if role == "echo":
            pub = node.create_publisher(Altitude, topic + "_back", t.PLAIN_QOS)
            node.create_subscription(Altitude, topic, pub.publish, t.PLAIN_QOS)
            while rclpy.ok():
                ex.spin_once(timeout_sec=0.5)
        elif role == "sink":
            for name, qos in _profiles().items():
                for tname, mtype in _types().items():
                    node.create_subscription(mtype, f"{topic}_{name}_{tname}", lambda _m: None,
                                             _reader_qos(qos))
            while rclpy.ok():
                ex.spin_once(timeout_sec=0.5)
        elif role == "source":
            pub = node.create_publisher(Altitude, topic, t.PLAIN_QOS)
            while pub.get_subscription_count() == 0:
                time.sleep(0.01)
            time.sleep(0.5)
            msg = Altitude()
            for _ in range(n):
                pub.publish(msg)
                time.sleep(0.0002)  # about 5 kHz, under what a take costs: no queue overflow
            time.sleep(1.0)
    except KeyboardInterrupt:
        pass
    finally:
        node.destroy_node()
        rclpy.try_shutdown()
    return 0


def _reader_qos(qos):
    """A reader that matches a writer of ``qos`` (volatile readers match both durabilities)."""
    from rclpy.qos import DurabilityPolicy, QoSProfile
    return QoSProfile(history=qos.history, depth=max(qos.depth, 10), reliability=qos.reliability,
                      durability=DurabilityPolicy.VOLATILE)


def _start_peer(role: str, topic: str, env: dict, n: int = 0, kind: str = "single") -> subprocess.Popen:
    return subprocess.Popen([sys.executable, __file__, "--peer", role, topic, str(n), kind], env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)


def _stop(p: subprocess.Popen) -> None:
    p.terminate()
    try:
        p.wait(5)
    except subprocess.TimeoutExpired:
        p.kill()
        p.wait()


def _wait_match(pub_or_sub, kind: str, timeout_s: float = 15.0) -> bool:
    deadline = time.monotonic() + timeout_s
    count = pub_or_sub.get_subscription_count if kind == "pub" else pub_or_sub.get_publisher_count
    while count() == 0 and time.monotonic() < deadline:
        time.sleep(0.02)
    time.sleep(0.3)
    return count() > 0


# ---------------------------------------------------------------- measures
def measure_publish(node, n: int) -> dict:
    """us per publish for each (QoS profile, type), one reader in a peer, paced at about
    1 kHz as the nodes publish (a burst fills reliable queues and measures something else);
    the calling thread's CPU time per call (thread_time_ns: what the node pays), and the
    wall time of the call."""
    out: dict = {}
    pubs = {}
    for name, qos in _profiles().items():
        for tname, mtype in _types().items():
            pubs[(name, tname)] = (node.create_publisher(mtype, f"floor_{name}_{tname}", qos), mtype)
    for (name, tname), (pub, mtype) in pubs.items():
        _wait_match(pub, "pub", 10.0)
    for (name, tname), (pub, mtype) in pubs.items():
        msg = mtype()
        costs, walls = [], []
        cpu, wall = time.thread_time_ns, time.perf_counter_ns
        for _ in range(n):
            c0, w0 = cpu(), wall()
            pub.publish(msg)
            walls.append(wall() - w0)
            costs.append(cpu() - c0)
            time.sleep(0.001)
        costs.sort()
        walls.sort()
        out.setdefault(name, {})[tname] = {"cpu_p50": round(costs[len(costs) // 2] / 1e3, 1),
                                           "cpu_mean": round(sum(costs) / n / 1e3, 1),
                                           "wall_p50": round(walls[len(walls) // 2] / 1e3, 1)}
    for pub, _ in pubs.values():
        node.destroy_publisher(pub)
    return out


def measure_construct(n: int) -> dict:
    """us to build each message type empty, and to set a header stamp."""
    out = {}
    for tname, mtype in _types().items():
        t0 = time.perf_counter()
        for _ in range(n):
            mtype()
        out[tname] = round((time.perf_counter() - t0) / n * 1e6, 2)
    return out


def measure_take(node, executor, env: dict, n: int) -> dict:
    """us of executor time per message taken (spin_once with a callback that does nothing)."""
    from hover_msgs.msg import Altitude
    from quad_sim.ros import topics as t
    got = [0]

    def cb(_m):
        got[0] += 1
    sub = node.create_subscription(Altitude, "floor_take", cb, t.PLAIN_QOS)
    src = _start_peer("source", "floor_take", env, n)
    try:
        deadline = time.monotonic() + 60.0
        busy = 0.0
        while got[0] == 0 and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.1)
        first = got[0]
        cpu0 = time.process_time()
        w0 = time.perf_counter()
        last_t = w0
        while got[0] < n and time.monotonic() < deadline:
            before = got[0]
            executor.spin_once(timeout_sec=0.5)
            if got[0] == before and time.perf_counter() - last_t > 0.5:
                break  # the source is done
            if got[0] != before:
                last_t = time.perf_counter()
        busy = time.process_time() - cpu0
        taken = got[0] - first
    finally:
        _stop(src)
        node.destroy_subscription(sub)
    return {"messages": taken, "cpu_us_per_take": round(busy / max(taken, 1) * 1e6, 1),
            "wall_s": round(time.perf_counter() - w0, 2)}


def measure_pingpong(node, executor, env: dict, seconds: float, kind: str = "single") -> dict:
    """Round trips per second, reliable volatile depth 10, two processes, one message in flight."""
    from hover_msgs.msg import Altitude
    from quad_sim.ros import topics as t
    echo = _start_peer("echo", "floor_ping", env, kind=kind)
    back = [0]

    def cb(_m):
        back[0] += 1
    pub = node.create_publisher(Altitude, "floor_ping", t.PLAIN_QOS)
    sub = node.create_subscription(Altitude, "floor_ping_back", cb, t.PLAIN_QOS)
    try:
        deadline = time.monotonic() + 20.0
        while (pub.get_subscription_count() == 0 or sub.get_publisher_count() == 0) \
                and time.monotonic() < deadline:
            executor.spin_once(timeout_sec=0.05)
        msg = Altitude()
        # warm-up: until answers come
        while back[0] == 0 and time.monotonic() < deadline:
            pub.publish(msg)
            executor.spin_once(timeout_sec=0.2)
        n = 0
        cpu0 = time.process_time()
        t0 = time.perf_counter()
        end = t0 + seconds
        while time.perf_counter() < end:
            want = back[0] + 1
            pub.publish(msg)
            while back[0] < want:
                executor.spin_once(timeout_sec=1.0)
                if time.perf_counter() > end + 2.0:
                    break
            n += 1
        wall = time.perf_counter() - t0
        cpu = time.process_time() - cpu0
    finally:
        _stop(echo)
        node.destroy_publisher(pub)
        node.destroy_subscription(sub)
    rt = n / wall
    return {"round_trips": n, "round_trips_per_s": round(rt, 1), "us_per_round_trip": round(1e6 / rt, 1),
            "lockstep_floor_rtf_500hz": round(rt / 500.0, 2),
            "cpu_pct_this_side": round(100 * cpu / wall, 1)}


def run(quick: bool = False) -> dict:
    import rclpy
    with Domain() as dom:
        env = dict(os.environ, **dom.env())
        os.environ.update(dom.env())
        rclpy.init()
        out: dict = {"take": {}, "pingpong": {}}
        try:
            node = rclpy.create_node("floor_bench")
            sink = _start_peer("sink", "floor", env)
            try:
                out["publish_us"] = measure_publish(node, 300 if quick else 1000)
            finally:
                _stop(sink)
                node.destroy_node()
            for _ in range(2):  # alternated, so both see the same load
                for kind in ("single", "events"):
                    node = rclpy.create_node("floor_bench")
                    ex = _executor(kind)
                    ex.add_node(node)
                    try:
                        out["take"].setdefault(kind, []).append(
                            measure_take(node, ex, env, 1500 if quick else 4000))
                        out["pingpong"].setdefault(kind, []).append(
                            measure_pingpong(node, ex, env, 3.0 if quick else 5.0, kind))
                    finally:
                        ex.shutdown()
                        node.destroy_node()
        finally:
            rclpy.try_shutdown()
    out["construct_us"] = measure_construct(5000)
    out["take_best_us"] = {k: min(x["cpu_us_per_take"] for x in v) for k, v in out["take"].items()}
    out["pingpong_best"] = {k: max(v, key=lambda p: p["round_trips_per_s"])
                            for k, v in out["pingpong"].items()}
    out["lockstep_floor_rtf_500hz"] = out["pingpong_best"]["single"]["lockstep_floor_rtf_500hz"]
    out["lockstep_floor_rtf_500hz_events"] = out["pingpong_best"]["events"]["lockstep_floor_rtf_500hz"]
    out["load_avg"] = os.getloadavg()
    return out


if __name__ == "__main__":
    if len(sys.argv) > 1 and sys.argv[1] == "--peer":
        sys.exit(peer_main(sys.argv[2], sys.argv[3], int(sys.argv[4]), sys.argv[5]))
    res = run("--quick" in sys.argv)
    (HERE / "floor.json").write_text(json.dumps(res, indent=1))
    print(json.dumps(res, indent=1))
