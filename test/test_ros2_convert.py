"""Message <-> YAML conversion of the workspace's ``ros2`` (tools/ros2_wheel), no DDS.

The expected texts are what ``ros2 topic echo`` of ROS 2 Jazzy prints for the
same messages (compared side by side when this was written).
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest
import yaml
from builtin_interfaces.msg import Time
from geometry_msgs.msg import Vector3Stamped
from hover_msgs.msg import ControllerState, MotorSpeeds
from nav_msgs.msg import Odometry
from rcl_interfaces.msg import FloatingPointRange, ParameterDescriptor
from sensor_msgs.msg import Image, JointState, NavSatFix
from shape_msgs.msg import SolidPrimitive
from std_msgs.msg import (Bool, Byte, ByteMultiArray, Char, Float32, Float64, Float64MultiArray,
                          Int8, Int16, String, UInt8MultiArray, UInt32, UInt64)

sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tools"))
from ros2_wheel import convert  # noqa: E402
from ros2_wheel.typenames import message_class  # noqa: E402

HEADER_ZERO = "header:\n  stamp:\n    sec: 0\n    nanosec: 0\n  frame_id: ''\n"


def test_nested_message_with_time_stamp():
    m = Vector3Stamped()
    m.header.stamp = Time(sec=12, nanosec=500000000)
    m.header.frame_id = "world"
    m.vector.z = 6.5
    assert convert.message_to_yaml(m) == (
        "header:\n  stamp:\n    sec: 12\n    nanosec: 500000000\n  frame_id: world\n"
        "vector:\n  x: 0.0\n  y: 0.0\n  z: 6.5\n")


def test_fixed_array_numpy_in_full_and_abbreviated():
    m = NavSatFix()
    m.position_covariance[0] = 1.5
    m.status.status = -1
    assert isinstance(m.position_covariance, np.ndarray)
    body = ("status:\n  status: -1\n  service: 0\nlatitude: 0.0\nlongitude: 0.0\n"
            "altitude: 0.0\n")
    assert convert.message_to_yaml(m) == (
        HEADER_ZERO + body + "position_covariance:\n- 1.5\n" + "- 0.0\n" * 8
        + "position_covariance_type: 0\n")
    assert convert.message_to_yaml(m, no_arr=True) == (
        HEADER_ZERO + body + "position_covariance: '<array type: double[9]>'\n"
        "position_covariance_type: 0\n")


def test_bounded_and_unbounded_sequences():
    prim = SolidPrimitive(type=1, dimensions=[1.0, 2.0])
    assert convert.message_to_yaml(prim, no_arr=True) == (
        "type: 1\ndimensions: '<sequence type: double[3], length: 2>'\n"
        "polygon:\n  points: '<sequence type: geometry_msgs/msg/Point32, length: 0>'\n")
    assert convert.message_to_yaml(prim) == (
        "type: 1\ndimensions:\n- 1.0\n- 2.0\npolygon:\n  points: []\n")
    desc = ParameterDescriptor(name="p", floating_point_range=[
        FloatingPointRange(from_value=0.0, to_value=1.0, step=0.5)])
    head = ("name: p\ntype: 0\ndescription: ''\nadditional_constraints: ''\nread_only: false\n"
            "dynamic_typing: false\n")
    assert convert.message_to_yaml(desc) == head + (
        "floating_point_range:\n- from_value: 0.0\n  to_value: 1.0\n  step: 0.5\n"
        "integer_range: []\n")
    assert convert.message_to_yaml(desc, no_arr=True) == head + (
        "floating_point_range: '<sequence type: rcl_interfaces/msg/FloatingPointRange[1], "
        "length: 1>'\ninteger_range: '<sequence type: rcl_interfaces/msg/IntegerRange[1], "
        "length: 0>'\n")


def test_string_sequences_truncated_and_strings_hidden():
    m = JointState(name=["a", "é"], position=[1.0, 2.0])
    assert convert.message_to_yaml(m, truncate_length=1) == (
        HEADER_ZERO + "name:\n- a\n- '...'\nposition:\n- 1.0\n- '...'\nvelocity: []\neffort: []\n")
    assert convert.message_to_yaml(String(data="long text"), no_str=True) == (
        "data: '<string length: <9>>'\n")
    assert convert.message_to_yaml(String(data='héllo: "x"')) == "data: 'héllo: \"x\"'\n"


@pytest.mark.parametrize("msg, text", [
    (Bool(data=True), "data: true\n"),
    (Byte(data=b"A"), "data: A\n"),
    (Char(data=65), "data: 65\n"),
    (Int8(data=-128), "data: -128\n"),
    (Int16(data=-300), "data: -300\n"),
    (UInt32(data=4294967295), "data: 4294967295\n"),
    (UInt64(data=2**64 - 1), "data: 18446744073709551615\n"),
    (Float32(data=0.5), "data: 0.5\n"),
    (Float64(data=3.0), "data: 3.0\n"),
    (ByteMultiArray(data=[b"a", b"\x01"]),
     "layout:\n  dim: []\n  data_offset: 0\ndata:\n- a\n- \"\\x01\"\n"),
    (UInt8MultiArray(data=[1, 2, 255]),
     "layout:\n  dim: []\n  data_offset: 0\ndata:\n- 1\n- 2\n- 255\n"),
])
def test_scalars_bytes_and_int_sizes(msg, text):
    assert convert.message_to_yaml(msg) == text


def test_flow_style_puts_sequences_inline():
    m = UInt8MultiArray(data=[1, 2, 255])
    assert convert.message_to_yaml(m, flow_style=True) == (
        "layout:\n  dim: []\n  data_offset: 0\ndata: [1, 2, 255]\n")


def test_workspace_messages():
    state = ControllerState(controller="pid", mode="control", setpoint_m=3.0, saturated=True)
    text = convert.message_to_yaml(state)
    assert text.startswith(HEADER_ZERO + "controller: pid\nmode: control\nsetpoint_m: 3.0\n")
    assert text.endswith("saturated: true\n")
    speeds = MotorSpeeds()
    assert convert.to_plain(speeds)["header"] == {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""}


# Every type above, filled from YAML text, equals the message built in Python.
ROUND_TRIPS = [
    ("std_msgs/msg/Float64", "{data: 3}", Float64(data=3.0)),
    ("std_msgs/msg/Float64", "{data: 1e-3}", Float64(data=0.001)),  # YAML 1.1 reads 1e-3 as text
    ("std_msgs/msg/Char", "{data: 65}", Char(data=65)),
    ("std_msgs/msg/Byte", "{data: 7}", Byte(data=b"\x07")),
    ("std_msgs/msg/ByteMultiArray", "{data: [1, 2]}", ByteMultiArray(data=[b"\x01", b"\x02"])),
    ("std_msgs/msg/UInt8MultiArray", "{data: [1, 2, 255]}", UInt8MultiArray(data=[1, 2, 255])),
    ("sensor_msgs/msg/Image", "{height: 1, width: 2, data: [0, 255]}",
     Image(height=1, width=2, data=[0, 255])),
    ("std_msgs/msg/Bool", "{data: false}", Bool(data=False)),
    ("std_msgs/msg/String", "{data: hello}", String(data="hello")),
    ("shape_msgs/msg/SolidPrimitive", "{type: 1, dimensions: [1.0, 2.0]}",
     SolidPrimitive(type=1, dimensions=[1.0, 2.0])),
    ("rcl_interfaces/msg/ParameterDescriptor",
     "{name: p, floating_point_range: [{from_value: 0.0, to_value: 1.0, step: 0.5}]}",
     ParameterDescriptor(name="p", floating_point_range=[
         FloatingPointRange(from_value=0.0, to_value=1.0, step=0.5)])),
]


@pytest.mark.parametrize("type_name, text, expected", ROUND_TRIPS)
def test_yaml_to_message(type_name, text, expected):
    msg = message_class(type_name)()
    assert convert.set_fields(msg, convert.parse_yaml_values(text)) == []
    assert msg == expected


def test_yaml_to_nested_message_and_fixed_array():
    msg = NavSatFix()
    convert.set_fields(msg, yaml.safe_load(
        "{header: {stamp: {sec: 1, nanosec: 2}, frame_id: gps}, status: {status: 1},"
        " position_covariance: [1, 2, 3, 4, 5, 6, 7, 8, 9]}"))
    assert msg.header.stamp == Time(sec=1, nanosec=2) and msg.header.frame_id == "gps"
    assert msg.status.status == 1
    np.testing.assert_array_equal(msg.position_covariance, np.arange(1.0, 10.0))


def test_every_echoed_message_reads_back_the_same():
    odom = Odometry(child_frame_id="base_link")
    odom.pose.pose.position.z = 8.0
    odom.pose.covariance[35] = 0.25
    for msg in (odom, NavSatFix(), JointState(name=["a"], position=[1.0]),
                ControllerState(controller="pd", saturated=True), SolidPrimitive(dimensions=[1.0])):
        again = type(msg)()
        convert.set_fields(again, yaml.safe_load(convert.message_to_yaml(msg)))
        assert again == msg


def test_header_auto_and_time_now_are_stamped_on_publish():
    msg = Vector3Stamped()
    setters = convert.set_fields(msg, {"header": "auto", "vector": {"z": 1.0}}, expand_auto=True)
    assert len(setters) == 1
    setters[0](Time(sec=5, nanosec=6))
    assert msg.header.stamp == Time(sec=5, nanosec=6)
    holder = message_class("builtin_interfaces/msg/Time")
    assert holder is Time


@pytest.mark.parametrize("type_name, values, message", [
    ("std_msgs/msg/Float64", {"nope": 1.0}, "'Float64' object has no attribute 'nope'"),
    ("std_msgs/msg/Float64", {"data": "abc"}, "field 'data': expected a number, got 'abc'"),
    ("std_msgs/msg/Float64", {"data": True}, "field 'data': expected a number, got True"),
    ("std_msgs/msg/Bool", {"data": "yes please"}, "field 'data': expected true or false, got 'yes please'"),
    ("std_msgs/msg/Int8", {"data": 1.5}, "field 'data': expected an integer, got 1.5"),
    ("geometry_msgs/msg/Vector3Stamped", {"vector": {"w": 1.0}}, "'Vector3' object has no attribute 'w'"),
    ("geometry_msgs/msg/Vector3Stamped", {"vector": 3.0},
     "vector: expected a mapping of fields, got 3.0"),
    ("sensor_msgs/msg/JointState", {"position": 1.0}, "field 'position': expected a list, got 1.0"),
    ("sensor_msgs/msg/NavSatFix", {"position_covariance": [1.0]},
     "field 'position_covariance': expected 9 values, got 1"),
    ("shape_msgs/msg/SolidPrimitive", {"dimensions": [1.0, 2.0, 3.0, 4.0]},
     "field 'dimensions': at most 3 values, got 4"),
    ("rmw_dds_common/msg/NodeEntitiesInfo", {"node_name": "n" * 257},
     "field 'node_name': at most 256 characters, got 257"),
])
def test_bad_values_name_the_field(type_name, values, message):
    with pytest.raises(convert.FieldError) as err:
        convert.set_fields(message_class(type_name)(), values)
    assert str(err.value) == message


def test_out_of_range_integer_names_the_field():
    with pytest.raises(convert.FieldError) as err:
        convert.set_fields(Int8(), {"data": 300})
    assert str(err.value) == "field 'data': 300 is outside the int8 range [-128, 127]"


def test_yaml_argument_must_be_a_mapping():
    assert convert.parse_yaml_values("") == {}
    with pytest.raises(convert.FieldError, match="needs to be a dictionary"):
        convert.parse_yaml_values("[1, 2]")
    with pytest.raises(yaml.YAMLError):
        convert.parse_yaml_values("{data: 3.0")


def test_float64_multi_array_layout():
    msg = Float64MultiArray()
    convert.set_fields(msg, yaml.safe_load(
        "{layout: {dim: [{label: x, size: 2, stride: 2}]}, data: [1.5, 2.5]}"))
    assert convert.message_to_yaml(msg) == (
        "layout:\n  dim:\n  - label: x\n    size: 2\n    stride: 2\n  data_offset: 0\n"
        "data:\n- 1.5\n- 2.5\n")


@pytest.mark.parametrize("value", ["yes", "null", "", "123", "a: b", "it's", "\x01", "é", "  x",
                                   "x\ny", "- item", "#hash", "~"])
def test_echo_writer_quotes_strings_as_pyyaml(value):
    """The fast block writer of echo and PyYAML agree, multi-line strings included."""
    expected = yaml.safe_dump({"data": value}, allow_unicode=True, sort_keys=False, width=2**31 - 1)
    assert convert.message_to_yaml(String(data=value)) == expected


@pytest.mark.parametrize("value", [1e-05, 1e20, -4.3e-13, 0.1, 1e16, float("nan"), float("inf"),
                                   float("-inf"), -0.0, 12345678901234567890.0])
def test_echo_writer_writes_floats_as_pyyaml(value):
    expected = yaml.safe_dump({"data": value}, sort_keys=False)
    assert convert.message_to_yaml(Float64(data=value)) == expected
