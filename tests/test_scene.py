"""A bag's 3-D scene (huhr_bag.scene): what Foxglove's 3-D panel needs, checked against the MJCF.

``huhr bag add-tf`` on the shipped golden floor bag (recorded without a scene) writes a copy with
/tf, /tf_static, /robot_description and the markers. Then:
- rosbags' AnyReader (the bag's own schemas, no project types) and the mcap-ros2 reader decode them;
- the chain world -> base_link -> thruster_3, looked up in the bag's TF, gives the MJCF site T3's
  world position, MuJoCo posing the MJCF from the bag's ground truth, to 1e-6 m at three instants;
- world -> base_link -> leg_2 at the recorded joint angle q puts the leg's arc where the MJCF has
  leg_2's capsules at qpos = q - pi (the URDF's joint value is the paper's q);
- the thrust arrows are T_j * THRUST_SCALE long, along each thruster's z.
The recorder's live scene is checked on a real run in tests/test_huhr_run.py.
"""

from __future__ import annotations

import math
import shutil
from pathlib import Path

import mujoco
import numpy as np
import pytest
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory
from rosbags.highlevel import AnyReader

from huhr_bag import scene
from huhr_bag.cli import add_parser
from huhr_bag.doctor import diagnose, recover
from huhr_bag.scene_cmd import add_scene
from huhr_core.command import main_with
from huhr_core.params import load_params
from huhr_core.scenario import load_scenario
from huhr_description.model import leg_arc, rotation_matrix
from huhr_sim_bridge.mjcf import build_mjcf

ROOT = Path(__file__).resolve().parents[1]
GOLDEN = ROOT / "bags/golden/floor"
SCENE = {"/tf", "/tf_static", "/robot_description", "/huhr/planes", "/huhr/thrust_markers"}


@pytest.fixture(scope="module")
def scene_bag(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """The golden floor bag without the scene its recorder wrote, given one again by huhr bag add-tf."""
    tmp = tmp_path_factory.mktemp("scene")
    plain = recover(GOLDEN / "bag", tmp / "floor_plain", exclude=SCENE).out
    assert not SCENE & set(diagnose(plain).topic_types())
    for name in ("params.yaml", "scenario.yaml"):  # huhr run's files beside the bag
        shutil.copy(GOLDEN / name, tmp / name)
    out = tmp / "floor_scene"
    result, used = add_scene(plain, out)
    assert any(str(tmp / "params.yaml") in line for line in used), used
    return result.out


def _read(bag: Path) -> tuple[dict[str, list], dict[str, str]]:
    """topic -> [(log_ns, message)] for the scene and the ground truth, decoded by AnyReader from the bag's schemas."""
    out: dict[str, list] = {}
    with AnyReader([bag]) as reader:
        types = {c.topic: c.msgtype for c in reader.connections}
        wanted = [c for c in reader.connections if c.topic in SCENE | {"/huhr/sim/ground_truth", "/huhr/joint_states", "/huhr/thrust"}]
        for conn, log_ns, raw in reader.messages(connections=wanted):
            out.setdefault(conn.topic, []).append((log_ns, reader.deserialize(raw, conn.msgtype)))
    return out, types


@pytest.fixture(scope="module")
def recorded(scene_bag: Path) -> dict[str, list]:
    return _read(scene_bag)[0]


def _pose(tf) -> tuple[np.ndarray, np.ndarray]:
    t, q = tf.transform.translation, tf.transform.rotation
    return np.array([t.x, t.y, t.z]), rotation_matrix((q.x, q.y, q.z, q.w))


def _stamp(header) -> int:
    return header.stamp.sec * 1_000_000_000 + header.stamp.nanosec


def _mjcf_model() -> tuple[mujoco.MjModel, mujoco.MjData]:
    sc = load_scenario(str(GOLDEN / "scenario.yaml"))
    model = mujoco.MjModel.from_xml_string(build_mjcf(load_params(GOLDEN / "params.yaml"), sc.terrain))
    return model, mujoco.MjData(model)


def test_the_scene_decodes_without_project_types(scene_bag: Path, recorded: dict[str, list]) -> None:
    _, types = _read(scene_bag)
    assert types["/tf"] == types["/tf_static"] == "tf2_msgs/msg/TFMessage"
    assert types["/robot_description"] == "std_msgs/msg/String"
    assert types["/huhr/planes"] == types["/huhr/thrust_markers"] == "visualization_msgs/msg/MarkerArray"
    n = len(recorded["/huhr/sim/ground_truth"])
    assert len(recorded["/tf"]) == n + len(recorded["/huhr/joint_states"])  # one per pose, one per joint reading
    assert len(recorded["/huhr/thrust_markers"]) == len(recorded["/huhr/thrust"]) and n > 200
    assert [len(recorded[t]) for t in ("/tf_static", "/robot_description", "/huhr/planes")] == [1, 1, 1]
    assert "<robot name=\"huhr\"" in recorded["/robot_description"][0][1].data
    static_tfs = {tf.child_frame_id: tf.header.frame_id for tf in recorded["/tf_static"][0][1].transforms}
    assert static_tfs == {"imu": "base_link", "range_sensor": "base_link", "depth_sensor": "base_link",
                          **{f"thruster_{j}": "base_link" for j in range(1, 9)}}
    seen: dict[str, int] = {}
    for path in sorted(scene_bag.glob("*.mcap")):
        with path.open("rb") as f:
            for _schema, channel, _message, decoded in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages(
                    topics=sorted(SCENE)):
                seen[channel.topic] = seen.get(channel.topic, 0) + 1
                if channel.topic == "/tf_static":
                    assert len(decoded.transforms) == 11  # imu, range_sensor, depth_sensor, thruster_1..8
    assert set(seen) == SCENE


def test_scene_messages_carry_their_sources_stamps(recorded: dict[str, list]) -> None:
    truth = {_stamp(m.header): log for log, m in recorded["/huhr/sim/ground_truth"]}
    poses = [(log, m.transforms[0]) for log, m in recorded["/tf"] if m.transforms[0].child_frame_id == "base_link"]
    assert len(poses) == len(truth)
    for log, tf in poses:
        assert tf.header.frame_id == "world" and truth[_stamp(tf.header)] == log


def test_world_to_thruster_3_is_the_mjcf_site(recorded: dict[str, list]) -> None:
    model, data = _mjcf_model()
    static_tfs = {tf.child_frame_id: _pose(tf) for tf in recorded["/tf_static"][0][1].transforms}
    truth = {_stamp(m.header): m for _, m in recorded["/huhr/sim/ground_truth"]}
    poses = {_stamp(tf.header): _pose(tf) for _, m in recorded["/tf"] for tf in m.transforms if tf.child_frame_id == "base_link"}
    stamps = sorted(poses)
    site = model.site("T3").id
    moved = []
    for stamp in (stamps[0], stamps[len(stamps) // 2], stamps[-1]):
        p_wb, r_wb = poses[stamp]
        p_bt, r_bt = static_tfs["thruster_3"]
        chain = p_wb + r_wb @ p_bt
        o = truth[stamp].pose.pose
        data.qpos[0:3] = [o.position.x, o.position.y, o.position.z]
        data.qpos[3:7] = [o.orientation.w, o.orientation.x, o.orientation.y, o.orientation.z]
        mujoco.mj_kinematics(model, data)
        assert np.abs(chain - data.site_xpos[site]).max() < 1e-6, (stamp, chain, data.site_xpos[site])
        assert np.abs(r_wb @ r_bt - data.site_xmat[site].reshape(3, 3)).max() < 1e-6
        moved.append(chain)
    assert np.linalg.norm(moved[-1] - moved[0]) > 0.05, "the robot should have walked between the first and last instant"


def test_the_legs_are_posed_from_joint_states_as_the_simulator_poses_them(recorded: dict[str, list]) -> None:
    model, data = _mjcf_model()
    params = load_params(GOLDEN / "params.yaml")
    truth = {_stamp(m.header): m for _, m in recorded["/huhr/sim/ground_truth"]}
    joints = {_stamp(m.header): m for _, m in recorded["/huhr/joint_states"]}
    tfs: dict[int, dict[str, tuple]] = {}
    for _, m in recorded["/tf"]:
        for tf in m.transforms:
            tfs.setdefault(_stamp(tf.header), {})[tf.child_frame_id] = _pose(tf)
    arc = leg_arc(params)
    mid = 0.5 * (arc[3] + arc[4])  # the centre of the leg's 4th capsule, in its link frame
    stamp = sorted(set(truth) & set(joints))[len(joints) // 3]
    o, js = truth[stamp].pose.pose, joints[stamp]
    data.qpos[0:3] = [o.position.x, o.position.y, o.position.z]
    data.qpos[3:7] = [o.orientation.w, o.orientation.x, o.orientation.y, o.orientation.z]
    for name, q in zip(js.name, js.position):
        data.qpos[model.jnt_qposadr[model.joint(name).id]] = q - math.pi
    mujoco.mj_kinematics(model, data)
    p_wb, r_wb = tfs[stamp]["base_link"]
    for i in (1, 2, 5):
        p_bl, r_bl = tfs[stamp][f"leg_{i}"]
        ours = p_wb + r_wb @ (p_bl + r_bl @ mid)
        assert np.abs(ours - data.geom_xpos[model.geom(f"leg_{i}_seg_3").id]).max() < 1e-6, i


def test_thrust_arrows_scale_with_the_command(recorded: dict[str, list]) -> None:
    log, cmd = recorded["/huhr/thrust"][len(recorded["/huhr/thrust"]) // 2]
    markers = {log2: m for log2, m in recorded["/huhr/thrust_markers"]}[log].markers
    assert [m.header.frame_id for m in markers] == [f"thruster_{j}" for j in range(1, 9)]
    for m, t in zip(markers, cmd.thrust):
        assert m.points[1].z == pytest.approx(t * scene.THRUST_SCALE, abs=1e-12) and m.points[0].z == 0.0
    assert any(abs(t) > 0.5 for t in cmd.thrust)


def test_add_tf_refuses_a_bag_that_has_a_scene_and_names_it(scene_bag: Path, tmp_path: Path, capsys: pytest.CaptureFixture) -> None:
    assert main_with([add_parser], ["bag", "add-tf", str(scene_bag), "--out", str(tmp_path / "again")]) == 2
    out = capsys.readouterr()
    assert "already has" in out.out + out.err and "/tf" in out.out + out.err and "Traceback" not in out.err
    assert main_with([add_parser], ["bag", "add-tf", str(tmp_path / "nothing")]) == 2


def test_a_drivers_odometry_gives_odom_to_base_link_and_one_parent_only() -> None:
    """On a robot there is no ground truth: a driver's ``odom`` (nav_msgs/Odometry) gives its own
    parent -> child; once the pose comes from one topic, another Odometry topic is not used too."""
    params = load_params(GOLDEN / "params.yaml")
    s = scene.Scene(params, None, "/robot")
    store = s.store

    def odom(frame: str, x: float, stamp_ns: int) -> bytes:
        msg = s._new("nav_msgs/msg/Odometry", header=s._header(stamp_ns, frame), child_frame_id="base_link")
        msg.pose.pose.position.x = x
        msg.pose.pose.orientation.w = 1.0
        return bytes(store.serialize_cdr(msg, "nav_msgs/msg/Odometry"))

    (tf,) = s.derive("/robot/odom", odom("odom", 1.5, 7_000_000_000))
    assert tf.topic == "/tf" and tf.stamp_ns == 7_000_000_000
    (t,) = store.deserialize_cdr(tf.data, "tf2_msgs/msg/TFMessage").transforms
    assert (t.header.frame_id, t.child_frame_id, t.transform.translation.x) == ("odom", "base_link", 1.5)
    assert s.derive("/robot/sim/ground_truth", odom("world", 0.0, 7_000_000_000)) == []
    assert s.derive("/huhr/odom", odom("odom", 1.0, 0)) == []  # another robot's namespace
    assert [d.topic for d in s.static(0)] == ["/robot_description", "/tf_static"]  # no scenario: no planes
