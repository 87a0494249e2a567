#!/usr/bin/python3
"""Independent ROS1 bag reader/writer for the BagReader/BagWriter tests (Debian python3-rosbag).

Run with /usr/bin/python3 (Debian's interpreter, which has python3-rosbag and genpy).

  bag_tool.py dump BAG                 print JSON: every connection's topic, type, md5sum, count,
                                       the md5 genpy computes from the stored definition text,
                                       and the first message of each topic decoded through
                                       rosbag's dynamic message classes
  bag_tool.py write BAG COMPRESSION    write a bag of every kind (none|bz2|lz4) using message
                                       classes generated from the definition texts below; print
                                       JSON of what was written

No sensor_msgs Python package is installed, so message classes come from genpy.dynamic and the
definition texts here (comments stripped; md5 ignores comments).
"""
import json
import struct
import sys

import genpy
import genpy.dynamic
import rosbag

SEP = "=" * 80 + "\n"
HEADER = "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n"

IMU_TEXT = (
    "Header header\n"
    "geometry_msgs/Quaternion orientation\nfloat64[9] orientation_covariance\n"
    "geometry_msgs/Vector3 angular_velocity\nfloat64[9] angular_velocity_covariance\n"
    "geometry_msgs/Vector3 linear_acceleration\nfloat64[9] linear_acceleration_covariance\n"
    + SEP + HEADER
    + SEP + "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n"
    + SEP + "MSG: geometry_msgs/Vector3\nfloat64 x\nfloat64 y\nfloat64 z\n")

IMAGE_TEXT = (
    "Header header\nuint32 height\nuint32 width\nstring encoding\nuint8 is_bigendian\n"
    "uint32 step\nuint8[] data\n" + SEP + HEADER)

COMPRESSED_TEXT = "Header header\nstring format\nuint8[] data\n" + SEP + HEADER

CLOUD_TEXT = (
    "Header header\nuint32 height\nuint32 width\nPointField[] fields\nbool is_bigendian\n"
    "uint32 point_step\nuint32 row_step\nuint8[] data\nbool is_dense\n" + SEP + HEADER
    + SEP + "MSG: sensor_msgs/PointField\n"
    "uint8 INT8    = 1\nuint8 UINT8   = 2\nuint8 INT16   = 3\nuint8 UINT16  = 4\n"
    "uint8 INT32   = 5\nuint8 UINT32  = 6\nuint8 FLOAT32 = 7\nuint8 FLOAT64 = 8\n"
    "string name\nuint32 offset\nuint8  datatype\nuint32 count\n")

CUSTOM_TEXT = (
    "Header header\nuint64 timebase\nuint32 point_num\nuint8 lidar_id\nuint8[3] rsvd\n"
    "CustomPoint[] points\n" + SEP + HEADER
    + SEP + "MSG: livox_ros_driver/CustomPoint\n"
    "uint32 offset_time\nfloat32 x\nfloat32 y\nfloat32 z\nuint8 reflectivity\nuint8 tag\n"
    "uint8 line\n")

STRING_TEXT = "string data\n"

DATATYPE_SIZE = {1: 1, 2: 1, 3: 2, 4: 2, 5: 4, 6: 4, 7: 4, 8: 8}
DATATYPE_FMT = {1: "b", 2: "B", 3: "h", 4: "H", 5: "i", 6: "I", 7: "f", 8: "d"}


def classes(datatype, text):
    return genpy.dynamic.generate_dynamic(datatype, text)


def stamp_ns(t):
    return t.secs * 1000000000 + t.nsecs


def to_time(ns):
    return genpy.Time(ns // 1000000000, ns % 1000000000)


def summarize(msg):
    t = msg._type
    if t == "sensor_msgs/Imu":
        return {"stamp_ns": stamp_ns(msg.header.stamp),
                "gyro": [msg.angular_velocity.x, msg.angular_velocity.y, msg.angular_velocity.z],
                "accel": [msg.linear_acceleration.x, msg.linear_acceleration.y,
                          msg.linear_acceleration.z],
                "orientation_covariance0": msg.orientation_covariance[0]}
    if t == "sensor_msgs/Image":
        data = bytearray(msg.data)
        return {"stamp_ns": stamp_ns(msg.header.stamp), "encoding": msg.encoding,
                "width": msg.width, "height": msg.height, "step": msg.step,
                "data_len": len(data), "data_sum": sum(data), "first_bytes": list(data[:6])}
    if t == "sensor_msgs/CompressedImage":
        data = bytearray(msg.data)
        return {"stamp_ns": stamp_ns(msg.header.stamp), "format": msg.format,
                "data_len": len(data), "magic": list(data[:4])}
    if t == "sensor_msgs/PointCloud2":
        data = bytes(msg.data)
        endian = ">" if msg.is_bigendian else "<"
        first = {}
        if msg.width * msg.height > 0:
            for f in msg.fields:
                if f.datatype in DATATYPE_FMT and f.offset + DATATYPE_SIZE[f.datatype] <= len(data):
                    first[f.name] = struct.unpack_from(endian + DATATYPE_FMT[f.datatype], data,
                                                       f.offset)[0]
        return {"stamp_ns": stamp_ns(msg.header.stamp), "width": msg.width, "height": msg.height,
                "point_step": msg.point_step, "row_step": msg.row_step,
                "fields": [[f.name, f.offset, f.datatype, f.count] for f in msg.fields],
                "first_point": first}
    if t in ("livox_ros_driver/CustomMsg", "livox_ros_driver2/CustomMsg"):
        p = msg.points[0] if msg.points else None
        return {"stamp_ns": stamp_ns(msg.header.stamp), "timebase": msg.timebase,
                "point_num": msg.point_num, "lidar_id": msg.lidar_id, "num_points": len(msg.points),
                "rsvd": list(bytearray(msg.rsvd)),
                "first_point": None if p is None else {
                    "offset_time": p.offset_time, "x": p.x, "y": p.y, "z": p.z,
                    "reflectivity": p.reflectivity, "tag": p.tag, "line": p.line}}
    return {"type": t}


def dump(path):
    out = {"topics": {}}
    with rosbag.Bag(path) as bag:
        for c in bag._connections.values():
            entry = out["topics"].setdefault(c.topic, {"type": c.datatype, "md5": c.md5sum,
                                                       "count": 0})
            cls = classes(c.datatype, c.msg_def)[c.datatype]
            entry["definition_md5"] = cls._md5sum
        info = bag.get_type_and_topic_info()
        for topic, tt in info.topics.items():
            out["topics"][topic]["count"] = tt.message_count
        seen = set()
        for topic, msg, t in bag.read_messages():
            if topic in seen:
                continue
            seen.add(topic)
            s = summarize(msg)
            s["bag_time_ns"] = stamp_ns(t)
            out["topics"][topic]["first"] = s
    print(json.dumps(out))


def make_cloud(cls, field_cls, stamp, fields, point_step, points, bigendian=False,
               row_step=None):
    """points: list of dicts name->value; fields: list of (name, offset, datatype)."""
    endian = ">" if bigendian else "<"
    data = bytearray(point_step * len(points))
    for i, p in enumerate(points):
        for name, offset, datatype in fields:
            struct.pack_into(endian + DATATYPE_FMT[datatype], data, i * point_step + offset,
                             p[name])
    msg = cls()
    msg.header.stamp = to_time(stamp)
    msg.header.frame_id = "lidar"
    msg.height = 1
    msg.width = len(points)
    msg.fields = [field_cls(name=n, offset=o, datatype=d, count=1) for n, o, d in fields]
    msg.is_bigendian = bigendian
    msg.point_step = point_step
    msg.row_step = point_step * len(points) if row_step is None else row_step
    msg.data = bytes(data)
    msg.is_dense = True
    return msg


def write(path, compression):
    imu_cls = classes("sensor_msgs/Imu", IMU_TEXT)["sensor_msgs/Imu"]
    image_cls = classes("sensor_msgs/Image", IMAGE_TEXT)["sensor_msgs/Image"]
    compressed_cls = classes("sensor_msgs/CompressedImage",
                             COMPRESSED_TEXT)["sensor_msgs/CompressedImage"]
    cloud_classes = classes("sensor_msgs/PointCloud2", CLOUD_TEXT)
    cloud_cls = cloud_classes["sensor_msgs/PointCloud2"]
    field_cls = cloud_classes["sensor_msgs/PointField"]
    custom_classes = classes("livox_ros_driver/CustomMsg", CUSTOM_TEXT)
    custom_cls = custom_classes["livox_ros_driver/CustomMsg"]
    point_cls = custom_classes["livox_ros_driver/CustomPoint"]
    string_cls = classes("std_msgs/String", STRING_TEXT)["std_msgs/String"]

    t0 = 1700000000 * 1000000000 + 123456789
    written = {"t0": t0, "imu": [], "clouds": {}}
    with rosbag.Bag(path, "w", compression=compression) as bag:
        for i in range(3):
            m = imu_cls()
            m.header.stamp = to_time(t0 + i * 5000000)
            m.orientation.w = 1.0
            m.orientation_covariance[0] = -1.0
            g = [0.01 * (i + 1), -0.02, 0.03]
            a = [0.1, 0.2 * (i + 1), 9.81]
            m.angular_velocity.x, m.angular_velocity.y, m.angular_velocity.z = g
            m.linear_acceleration.x, m.linear_acceleration.y, m.linear_acceleration.z = a
            bag.write("/imu", m, m.header.stamp)
            written["imu"].append({"t_ns": t0 + i * 5000000, "gyro": g, "accel": a})

        img = image_cls()
        img.header.stamp = to_time(t0 + 1000000)
        img.height, img.width, img.encoding, img.step = 3, 4, "mono8", 4
        img.data = bytes(range(10, 22))
        bag.write("/cam0/image", img, img.header.stamp)

        rgb = image_cls()
        rgb.header.stamp = to_time(t0 + 1000000)
        rgb.height, rgb.width, rgb.encoding, rgb.step = 2, 2, "bgr8", 6
        rgb.data = bytes([255, 0, 0, 0, 255, 0, 0, 0, 255, 10, 20, 30])  # BGR pixels
        bag.write("/cam1/image", rgb, rgb.header.stamp)

        odd = image_cls()
        odd.header.stamp = to_time(t0 + 2000000)
        odd.height, odd.width, odd.encoding, odd.step = 1, 2, "bayer_rggb8", 2
        odd.data = bytes([1, 2])
        bag.write("/cam2/image", odd, odd.header.stamp)

        pts = [{"x": 1.5, "y": -2.0, "z": 0.25, "intensity": 7.0, "ring": 3},
               {"x": 4.0, "y": 5.0, "z": -6.0, "intensity": 100.0, "ring": 15}]
        stamp = t0 + 3000000
        offsets = [1000, 2500000]
        # ouster_ros: t uint32 ns after stamp.
        ouster = [dict(p, t=o) for p, o in zip(pts, offsets)]
        bag.write("/ouster/points", make_cloud(
            cloud_cls, field_cls, stamp,
            [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 16, 7), ("t", 20, 6),
             ("ring", 26, 4)], 48, ouster), to_time(stamp))
        # the same, big-endian.
        bag.write("/ouster_be/points", make_cloud(
            cloud_cls, field_cls, stamp,
            [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 16, 7), ("t", 20, 6),
             ("ring", 26, 4)], 48, ouster, bigendian=True), to_time(stamp))
        # velodyne: time float32 s relative to stamp (here the stamp is at the scan's end).
        velo_stamp = stamp + 2500000
        velo = [dict(p, time=(o - 2500000) * 1e-9) for p, o in zip(pts, offsets)]
        bag.write("/velodyne_points", make_cloud(
            cloud_cls, field_cls, velo_stamp,
            [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 16, 7), ("ring", 20, 4),
             ("time", 24, 7)], 32, velo), to_time(velo_stamp))
        # hesai: timestamp float64 absolute s.
        hesai = [dict(p, timestamp=(stamp + o) * 1e-9) for p, o in zip(pts, offsets)]
        bag.write("/hesai/pandar", make_cloud(
            cloud_cls, field_cls, stamp,
            [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 16, 7), ("timestamp", 24, 8),
             ("ring", 32, 4)], 48, hesai), to_time(stamp))
        # livox_ros_driver2: timestamp float64 absolute ns, packed 26-byte points.
        livox = [dict(p, tag=0, line=p["ring"], timestamp=float(stamp + o))
                 for p, o in zip(pts, offsets)]
        bag.write("/livox/points", make_cloud(
            cloud_cls, field_cls, stamp,
            [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 12, 7), ("tag", 16, 2),
             ("line", 17, 2), ("timestamp", 18, 8)], 26, livox), to_time(stamp))
        written["clouds"] = {"stamp": stamp, "offsets": offsets, "points": pts}

        # malformed clouds: a field past point_step, and a row_step that does not match.
        bad = make_cloud(cloud_cls, field_cls, stamp,
                         [("x", 0, 7), ("y", 4, 7), ("z", 8, 7)], 12,
                         [{"x": 1.0, "y": 2.0, "z": 3.0}])
        bad.fields[2].offset = 10  # z at 10..14 > point_step 12
        bag.write("/bad/points", bad, to_time(stamp))
        bad2 = make_cloud(cloud_cls, field_cls, stamp, [("x", 0, 7), ("y", 4, 7), ("z", 8, 7)],
                          12, [{"x": 1.0, "y": 2.0, "z": 3.0}] * 2)
        bad2.row_step = 12  # 2 points of 12 bytes need 24
        bag.write("/bad/points", bad2, to_time(stamp + 1))

        cm = custom_cls()
        cm.header.stamp = to_time(stamp)
        cm.header.frame_id = "livox_frame"
        cm.timebase = stamp
        cm.lidar_id = 2
        cm.rsvd = [0, 0, 0]
        cm.points = [point_cls(offset_time=o, x=p["x"], y=p["y"], z=p["z"],
                               reflectivity=int(p["intensity"]), tag=16, line=p["ring"])
                     for p, o in zip(pts, offsets)]
        cm.point_num = len(cm.points)
        bag.write("/livox/lidar", cm, to_time(stamp))

        s = string_cls(data="not a sensor message")
        bag.write("/chatter", s, to_time(t0))
    print(json.dumps(written))


def main():
    if len(sys.argv) == 3 and sys.argv[1] == "dump":
        dump(sys.argv[2])
    elif len(sys.argv) == 4 and sys.argv[1] == "write":
        write(sys.argv[2], sys.argv[3])
    else:
        sys.stderr.write(__doc__)
        sys.exit(2)


if __name__ == "__main__":
    main()
