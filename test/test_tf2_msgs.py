"""tf2_msgs: the upstream Jazzy type, whichever install provides it.

The wheels have no tf2_msgs, so the wheel set-up builds ``vendor/tf2_msgs``, an
unchanged copy of upstream's (ros2/geometry2, branch jazzy); a stock install's
own is used there and the workspace never builds one (tools/bootstrap.py; the
stock emulation runs this module too, test/test_stock_jazzy.py). Either way the
type must be the upstream one, or real tools (tf2_ros, RViz2, rosbag2) on a
stock install would not match the sim's /tf over DDS: that is the type hash.
"""

from __future__ import annotations

import importlib.util
import json
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent

# RIHS01 type hash (REP 2011) of tf2_msgs/msg/TFMessage on ROS 2 Jazzy: the
# "hash_string" of share/tf2_msgs/msg/TFMessage.json as rosidl generates it from
# upstream's TFMessage.msg (ros2/geometry2 jazzy, 0.36.x), recorded in
# ../shared/notes/tf2-msgs-and-foxglove.md. Public code that talks to Jazzy graphs
# carries the same value (e.g. rmw_zenoh liveliness keys of /tf,
# "0/tf/tf2_msgs::msg::dds_::TFMessage_/RIHS01_e369d0f0...").
UPSTREAM_TFMESSAGE_HASH = "RIHS01_e369d0f05a23ae52508854b66f6aa0437f3449d652e8cbf22d5abe85d020f087"


def _bootstrap():
    spec = importlib.util.spec_from_file_location("bootstrap_for_tf2", ROOT / "tools" / "bootstrap.py")
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


@pytest.mark.ros
def test_tfmessage_type_hash_is_upstream_jazzys():
    from ament_index_python.packages import get_package_share_directory

    described = json.loads((Path(get_package_share_directory("tf2_msgs")) / "msg" / "TFMessage.json")
                           .read_text())
    hashes = {h["type_name"]: h["hash_string"] for h in described["type_hashes"]}
    assert hashes["tf2_msgs/msg/TFMessage"] == UPSTREAM_TFMESSAGE_HASH


@pytest.mark.ros
def test_the_workspace_builds_tf2_msgs_only_where_no_install_has_it():
    """Wheels: the tf2_msgs found is the workspace's (vendor/); stock: the install's, and
    the workspace has none (install/tf2_msgs would overlay the install's)."""
    from ament_index_python.packages import get_package_prefix

    prefix = Path(get_package_prefix("tf2_msgs"))
    if _bootstrap().stock_mode():
        assert not prefix.is_relative_to(ROOT), prefix
        assert not (ROOT / "install" / "tf2_msgs").exists()
    else:
        assert prefix == ROOT / "install" / "tf2_msgs"
        vendored = ROOT / "vendor" / "tf2_msgs"
        for name in ("msg/TFMessage.msg", "msg/TF2Error.msg", "srv/FrameGraph.srv",
                     "action/LookupTransform.action"):
            assert (prefix / "share" / "tf2_msgs" / name).read_text() == (vendored / name).read_text()


@pytest.mark.dds
def test_a_tf_publisher_announces_the_upstream_hash_over_dds(ros):
    from tf2_msgs.msg import TFMessage

    from quad_sim.ros import topics

    pub = ros.node.create_publisher(TFMessage, topics.TF, topics.TF_QOS)
    try:
        infos = ros.node.get_publishers_info_by_topic(topics.TF)
        assert [str(i.topic_type_hash) for i in infos] == [UPSTREAM_TFMESSAGE_HASH]
        assert infos[0].topic_type == "tf2_msgs/msg/TFMessage"
    finally:
        ros.node.destroy_publisher(pub)
