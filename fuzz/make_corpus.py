#!/usr/bin/python3
"""Writes the seed corpora of the fuzz targets into fuzz/corpus/<target>/ (run with Debian's
/usr/bin/python3, which has python3-rosbag and genpy). Small files only: a few KB each.

  fuzz/make_corpus.py [REPO_ROOT]

Bags use tests/io/rosbag/bag_tool.py's message definitions (genpy dynamic classes); decoder
seeds are the raw serialized messages of such a bag, prefixed with the decoder's selector byte
(fuzz/entries/decoders.h); estimator seeds are op streams as fuzz/entries/estimator.h reads them.
"""
import os
import shutil
import struct
import sys
import tempfile
import zlib

ROOT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else
                       os.path.join(os.path.dirname(__file__), ".."))
sys.path.insert(0, os.path.join(ROOT, "tests", "io", "rosbag"))
import bag_tool  # noqa: E402
import rosbag  # noqa: E402

CORPUS = os.path.join(ROOT, "fuzz", "corpus")


def out(target, name, data):
    d = os.path.join(CORPUS, target)
    os.makedirs(d, exist_ok=True)
    with open(os.path.join(d, name), "wb") as f:
        f.write(data if isinstance(data, bytes) else data.encode())


def tiny_png(width=4, height=3, gray=True):
    raw = b"".join(b"\x00" + bytes((x * 40 + y * 20) % 256 for x in range(width))
                   for y in range(height))
    def chunk(kind, body):
        return (struct.pack(">I", len(body)) + kind + body +
                struct.pack(">I", zlib.crc32(kind + body) & 0xffffffff))
    ihdr = struct.pack(">IIBBBBB", width, height, 8, 0 if gray else 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(raw)) +
            chunk(b"IEND", b""))


def write_bags(tmp):
    C = bag_tool.classes
    imu_cls = C("sensor_msgs/Imu", bag_tool.IMU_TEXT)["sensor_msgs/Imu"]
    image_cls = C("sensor_msgs/Image", bag_tool.IMAGE_TEXT)["sensor_msgs/Image"]
    comp_cls = C("sensor_msgs/CompressedImage",
                 bag_tool.COMPRESSED_TEXT)["sensor_msgs/CompressedImage"]
    cloud = C("sensor_msgs/PointCloud2", bag_tool.CLOUD_TEXT)
    custom = C("livox_ros_driver/CustomMsg", bag_tool.CUSTOM_TEXT)
    t0 = 1700000000 * 1000000000
    T = bag_tool.to_time
    pts = [{"x": 1.5, "y": -2.0, "z": 0.25, "intensity": 7.0, "ring": 3, "t": 1000},
           {"x": 4.0, "y": 5.0, "z": -6.0, "intensity": 100.0, "ring": 15, "t": 2500000}]

    def imu(i):
        m = imu_cls()
        m.header.stamp = T(t0 + i * 5000000)
        m.orientation.w = 1.0
        m.linear_acceleration.z = 9.81
        m.angular_velocity.x = 0.01 * i
        return m

    def livox():
        m = custom["livox_ros_driver/CustomMsg"]()
        m.header.stamp = T(t0 + 3000000)
        m.timebase = t0 + 3000000
        m.rsvd = [0, 0, 0]
        P = custom["livox_ros_driver/CustomPoint"]
        m.points = [P(offset_time=p["t"], x=p["x"], y=p["y"], z=p["z"], reflectivity=7, tag=16,
                      line=p["ring"]) for p in pts]
        m.point_num = len(m.points)
        return m

    def ouster():
        return bag_tool.make_cloud(
            cloud["sensor_msgs/PointCloud2"], cloud["sensor_msgs/PointField"], t0 + 3000000,
            [("x", 0, 7), ("y", 4, 7), ("z", 8, 7), ("intensity", 16, 7), ("t", 20, 6),
             ("ring", 26, 4)], 32, pts)

    def mono():
        m = image_cls()
        m.header.stamp = T(t0 + 1000000)
        m.height, m.width, m.encoding, m.step = 3, 4, "mono8", 4
        m.data = bytes(range(10, 22))
        return m

    def png():
        m = comp_cls()
        m.header.stamp = T(t0 + 2000000)
        m.format = "mono8; png compressed"
        m.data = tiny_png()
        return m

    bags = {
        "imu_livox_none.bag": ("none", [("/livox/imu", imu(0)), ("/livox/imu", imu(1)),
                                        ("/livox/lidar", livox()), ("/livox/imu", imu(2))]),
        "imu_ouster_image_lz4.bag": ("lz4", [("/imu", imu(0)), ("/cam0/image", mono()),
                                             ("/ouster/points", ouster()), ("/imu", imu(1))]),
        "png_bz2.bag": ("bz2", [("/imu", imu(0)), ("/cam0/compressed", png())]),
    }
    paths = []
    for name, (compression, msgs) in bags.items():
        path = os.path.join(tmp, name)
        with rosbag.Bag(path, "w", compression=compression) as bag:
            for topic, m in msgs:
                bag.write(topic, m, m.header.stamp)
        paths.append(path)
        with open(path, "rb") as f:
            out("bag", name, f.read())
    return paths


SELECTOR = {"sensor_msgs/Imu": 0, "sensor_msgs/Image": 1, "sensor_msgs/CompressedImage": 2,
            "sensor_msgs/PointCloud2": 3, "livox_ros_driver/CustomMsg": 4}


def decoder_seeds(bag_paths, tmp):
    full = os.path.join(tmp, "full.bag")  # bag_tool's bag: every cloud layout, odd encodings
    with open(os.devnull, "w") as devnull:
        old = sys.stdout
        sys.stdout = devnull
        try:
            bag_tool.write(full, "none")
        finally:
            sys.stdout = old
    n = 0
    for path in bag_paths + [full]:
        with rosbag.Bag(path) as bag:
            for topic, msg, t in bag.read_messages(raw=True):
                datatype, data = msg[0], msg[1]
                if datatype not in SELECTOR:
                    continue
                out("decoders", "%02d_%s" % (n, topic.strip("/").replace("/", "_")),
                    bytes([SELECTOR[datatype]]) + bytes(data))
                n += 1
    # Selector 5: a layout (height, width u16, fields..., bigendian, point_step, row, dense) +
    # stamp + data, as FuzzLayout reads it: x,y,z float32 at 0,4,8 and t uint32 at 12.
    fields = b"".join(bytes([name, 0, off, 7 if name < 3 else 6, 1])
                      for name, off in [(0, 0), (1, 4), (2, 8), (9, 12)])
    layout = bytes([1]) + struct.pack("<H", 2) + bytes([4]) + fields + bytes([1, 0, 16, 1, 1])
    data = struct.pack("<fffI", 1, 2, 3, 10) + struct.pack("<fffI", 4, 5, 6, 20)
    out("decoders", "layout_xyzt", bytes([5]) + layout + struct.pack("<Q", t0_ns()) + data)
    # Selector 6: raw image: encoding index, width, height, step, bigendian, pixels.
    out("decoders", "raw_mono8", bytes([6, 0, 0, 4, 0, 3, 0]) + struct.pack("<H", 4) +
        bytes([0]) + bytes(range(12)))
    out("decoders", "raw_mono16", bytes([6, 5, 0, 2, 0, 2, 0]) + struct.pack("<H", 4) +
        bytes([1]) + bytes(range(8)))


def t0_ns():
    return 1700000000 * 1000000000


def estimator_seeds():
    def stream(num_cameras, config, seconds, images):
        b = bytearray([num_cameras] + [0] * num_cameras + [5, config])
        for i in range(int(seconds * 200)):
            b += bytes([0, 0, 0])                 # IMU 5 ms later, nominal
            if i % 20 == 19:
                b += bytes([150, 60, 0])          # a scan of 60 room points
            if images and i % 20 == 18:
                for cam in range(num_cameras):
                    b += bytes([200, cam + 1, 0, 1, 128])  # camera `cam`, an 8x8 image
        return bytes(b)
    out("estimator", "still_lio", stream(0, 0b00000010, 0.6, False))
    out("estimator", "still_2cam_vision", stream(2, 0b00000011, 0.6, True))
    bent = bytearray(stream(0, 0b00100010, 0.4, False))
    bent += bytes([150, 40, 200] + [0, 0] * 40)   # a bent scan
    bent += bytes([0, 250, 255, 0, 0, 0, 0, 0, 0])  # IMU backwards with raw values
    bent += bytes([240]) + struct.pack("<q", -500000000)  # time step back
    bent += bytes([150, 0, 0])                    # an empty scan
    out("estimator", "bent", bytes(bent))


def text_seeds():
    for target in ("calib_yaml", "config_yaml", "scenario_yaml"):
        os.makedirs(os.path.join(CORPUS, target), exist_ok=True)
    shutil.copy(os.path.join(ROOT, "estimator", "config", "sim_3cam.yaml"),
                os.path.join(CORPUS, "calib_yaml", "sim_3cam.yaml"))
    out("calib_yaml", "kalibr_lio.yaml", """cam0:
  camera_model: pinhole
  distortion_model: equidistant
  intrinsics: [300.0, 300.5, 320.0, 240.0]
  distortion_coeffs: [0.01, -0.002, 0.0003, 0.0]
  resolution: [640, 480]
  rostopic: /cam0/image_raw
  timeshift_cam_imu: 0.001
  T_cam_imu: [[0, -1, 0, 0.01], [0, 0, -1, 0.02], [1, 0, 0, 0.03], [0, 0, 0, 1]]
lidar:
  type: ouster
  topic: /os_cloud_node/points
  T_b_l: [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0.1, 0, 0, 0, 1]
  max_range_m: 120
imu:
  topic: /os_cloud_node/imu
  update_rate: 100
  accelerometer_noise_density: 2.0e-3
  accelerometer_random_walk: 3.0e-3
  gyroscope_noise_density: 1.7e-4
  gyroscope_random_walk: 2.0e-5
  accel_unit: g
""")
    for name in ("default.yaml", "lio_mid360.yaml"):
        shutil.copy(os.path.join(ROOT, "estimator", "config", name),
                    os.path.join(CORPUS, "config_yaml", name))
    for name in ("turning.yaml", "corridor.yaml", "handheld.yaml"):
        shutil.copy(os.path.join(ROOT, "scenes", "scenarios", name),
                    os.path.join(CORPUS, "scenario_yaml", name))
    out("tum", "two_poses.tum", "# timestamp tx ty tz qx qy qz qw\n"
        "1305031098.6659 1.3563 0.6305 1.6380 0.6132 0.5962 -0.3311 -0.3986\n"
        "1305031098.676000000 1.3569 0.6300 1.6381 0.6129 0.5966 -0.3316 -0.3980\n\n")
    out("tum", "exponents.tum", "1e3 0 0 0 0 0 0 1\n1000.5 -1.5e-3 2 3 0 0 0.7071068 0.7071068\n")
    out("csv", "velocity.csv", "#t_ns,vx,vy,vz\n1700000000000000000,0.5,-0.25,1e-3\n"
        "1700000000005000000,nan,inf,-inf\n")
    out("csv", "quoted.csv", 'name,value,note\n"a,b",1,"say ""hi"""\ncam0,2.5,\n')
    out("mujoco_scene", "box_light.xml", """<mujoco model="fuzz">
  <visual><global offwidth="64" offheight="48"/><headlight ambient="0.2 0.2 0.2"/></visual>
  <worldbody>
    <light name="sun" pos="0 0 3" dir="0 0 -1" diffuse="0.8 0.8 0.8"/>
    <geom name="floor" type="plane" size="5 5 0.1" rgba="0.5 0.5 0.5 1"/>
    <geom type="box" pos="1 0 0.5" size="0.5 0.5 0.5"/>
    <body name="rig" mocap="true" pos="0 0 1">
      <camera name="cam" fovy="60"/>
      <geom type="sphere" size="0.05" contype="0" conaffinity="0"/>
    </body>
  </worldbody>
</mujoco>
""")
    out("mujoco_scene", "mesh_texture.xml", """<mujoco>
  <asset>
    <texture name="grid" type="2d" builtin="checker" width="16" height="16" rgb1="1 1 1" rgb2="0 0 0"/>
    <material name="m" texture="grid" texrepeat="2 2" texuniform="true"/>
    <mesh name="tet" vertex="0 0 0 1 0 0 0 1 0 0 0 1"/>
  </asset>
  <worldbody>
    <light name="a" pos="0 0 2"/><light name="b" pos="1 1 2" directional="true"/>
    <geom type="mesh" mesh="tet" material="m"/>
    <geom type="cylinder" size="0.2 0.5" pos="2 0 0" zaxis="1 0 0"/>
  </worldbody>
</mujoco>
""")


def main():
    tmp = tempfile.mkdtemp()
    try:
        bags = write_bags(tmp)
        decoder_seeds(bags, tmp)
        estimator_seeds()
        text_seeds()
    finally:
        shutil.rmtree(tmp)


if __name__ == "__main__":
    main()
