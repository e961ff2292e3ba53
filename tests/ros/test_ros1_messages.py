"""The ROS 1 node's output message classes: same wire bytes as genpy's, header kept."""

from __future__ import annotations

import io

import numpy as np
import pytest

from clearwater.ros.ros1_node import keep_header, view_image_data


@pytest.fixture(scope="module")
def msgs(rospy):
    from sensor_msgs.msg import CompressedImage, Image

    return Image, CompressedImage


def _wire(msg, seq: int = 7) -> bytes:
    import rospy.msg

    buff = io.BytesIO()
    rospy.msg.serialize_message(buff, seq, msg)  # what rospy's publisher does
    return buff.getvalue()


def _image(cls, data):
    msg = cls(height=3, width=5, encoding="bgr8", is_bigendian=0, step=15, data=data)
    msg.header.seq, msg.header.frame_id = 41, "camera"
    msg.header.stamp.secs, msg.header.stamp.nsecs = 12, 345
    return msg


def test_image_with_array_data_serialises_to_the_bytes_genpy_writes(msgs):
    Image, _ = msgs
    data = np.arange(45, dtype=np.uint8)
    Out = keep_header(Image, buffer_data=True)
    stock = _wire(_image(keep_header(Image), data.tobytes()))
    fast_msg = _image(Out, data)
    assert _wire(fast_msg) == stock
    assert fast_msg.data is data  # the message is left as it was
    back = Image().deserialize(stock[4:])
    assert back.header.seq == 41 and back.header.frame_id == "camera"  # not rospy's counter (7)
    assert back.data == data.tobytes() and (back.height, back.width, back.step) == (3, 5, 15)


def test_image_with_bytes_data_serialises_as_genpy_does(msgs):
    Image, _ = msgs
    Out = keep_header(Image, buffer_data=True)
    payload = bytes(range(45))
    assert _wire(_image(Out, payload)) == _wire(_image(keep_header(Image), payload))


def test_compressed_image_with_array_data_serialises_to_the_bytes_genpy_writes(msgs):
    _, CompressedImage = msgs
    data = np.frombuffer(b"\xff\xd8 not really a jpeg \xff\xd9", dtype=np.uint8)
    fast = keep_header(CompressedImage, buffer_data=True)(format="jpeg", data=data)
    stock = keep_header(CompressedImage)(format="jpeg", data=data.tobytes())
    for m in (fast, stock):
        m.header.seq = 3
    assert _wire(fast) == _wire(stock)
    assert CompressedImage().deserialize(_wire(fast)[4:]).data == data.tobytes()


def test_keep_header_leaves_seq_and_type_alone(msgs):
    Image, _ = msgs
    Out = keep_header(Image, buffer_data=True)
    assert Out._type == Image._type and Out._md5sum == Image._md5sum
    assert Image._has_header and not Out._has_header
    assert Out.__slots__ == Image.__slots__  # genpy's field list (repr, ==) is the parent's


@pytest.mark.parametrize("frame_id", ["", "camera", "k\u00e4mera_optical_frame"])
def test_view_image_data_deserialises_the_fields_genpy_does_with_data_a_view(msgs, frame_id):
    Image, _ = msgs
    data = np.random.default_rng(1).integers(0, 256, 45, dtype=np.uint8).tobytes()
    msg = _image(keep_header(Image), data)
    msg.header.frame_id = frame_id
    wire = _wire(msg)[4:]  # without rospy's length prefix, as deserialize gets it
    stock = Image().deserialize(wire)
    view = view_image_data(Image)().deserialize(wire)
    assert isinstance(view.data, memoryview) and view.data.obj is wire  # no copy of the pixels
    assert bytes(view.data) == stock.data == data
    for field in ("header", "height", "width", "encoding", "is_bigendian", "step"):
        assert getattr(view, field) == getattr(stock, field), field
    assert view_image_data(Image)._md5sum == Image._md5sum


def test_view_image_data_on_a_truncated_buffer_behaves_as_genpy(msgs):
    import genpy

    Image, _ = msgs
    wire = _wire(_image(keep_header(Image), bytes(45)))[4:]
    for cut in (3, 14, 30):
        with pytest.raises(genpy.DeserializationError):
            Image().deserialize(wire[:cut])
        with pytest.raises(genpy.DeserializationError):
            view_image_data(Image)().deserialize(wire[:cut])
    short = wire[:-10]  # the pixels cut short: both give the data there is
    assert bytes(view_image_data(Image)().deserialize(short).data) == Image().deserialize(short).data
