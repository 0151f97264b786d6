#!/usr/bin/python3
"""Writes assets/hrp4/hrp4.urdf from the figures of a public HRP-4 URDF.

Keeps the 30 body joints (legs 2x6, chest 2, neck 2, arms 2x7) with their names, axes, origins,
limits, masses and inertias; merges hands and fingers (at zero finger angles) into the wrists;
adds sole, force-sensor and IMU frames and primitive collision geometry (sole boxes, thigh and
shank capsules made of a cylinder and two spheres, since URDF has no capsule).

Usage: make_urdf.py REFERENCE.urdf OUTPUT.urdf
"""
import math
import sys
import xml.etree.ElementTree as ET

import numpy as np

BODY_JOINTS = (
    [f"{s}_{j}" for s in "RL" for j in ("HIP_Y", "HIP_R", "HIP_P", "KNEE_P", "ANKLE_P", "ANKLE_R")]
    + ["CHEST_P", "CHEST_Y", "NECK_Y", "NECK_P"]
    + [f"{s}_{j}" for s in "RL" for j in ("SHOULDER_P", "SHOULDER_R", "SHOULDER_Y", "ELBOW_P",
                                           "WRIST_Y", "WRIST_P", "WRIST_R")]
)

# The project's one sole size (see README.md): the paper controller's support rectangle.
SOLE_HALF_LENGTH_M = 0.112
SOLE_HALF_WIDTH_M = 0.065
SOLE_THICKNESS_M = 0.02      # collision box sits above the sole frame, inside the foot
ANKLE_TO_SOLE_M = 0.093
THIGH_RADIUS_M, SHANK_RADIUS_M = 0.055, 0.045


def vec(text, default="0 0 0"):
    return np.array([float(x) for x in (text or default).split()])


def rpy_matrix(rpy):
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([[cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
                     [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
                     [-sp, cp * sr, cp * cr]])


def origin_of(elem):
    o = elem.find("origin")
    if o is None:
        return np.eye(3), np.zeros(3)
    return rpy_matrix(vec(o.get("rpy"))), vec(o.get("xyz"))


def inertial_of(link):
    """(mass, com, inertia about com) in the link frame, or None."""
    inertial = link.find("inertial")
    if inertial is None:
        return None
    R, p = origin_of(inertial)
    m = float(inertial.find("mass").get("value"))
    a = inertial.find("inertia").attrib
    I = np.array([[float(a["ixx"]), float(a["ixy"]), float(a["ixz"])],
                  [float(a["ixy"]), float(a["iyy"]), float(a["iyz"])],
                  [float(a["ixz"]), float(a["iyz"]), float(a["izz"])]])
    return m, p, R @ I @ R.T


def combine(parts):
    """Mass-weighted union of (mass, com, inertia-about-com) given in one frame."""
    m = sum(q[0] for q in parts)
    c = sum(q[0] * q[1] for q in parts) / m
    I = np.zeros((3, 3))
    for mi, ci, Ii in parts:
        d = ci - c
        I += Ii + mi * (d @ d * np.eye(3) - np.outer(d, d))
    return m, c, I


def fmt(values):
    return " ".join(f"{v:.10g}" for v in values)


def main(ref_path, out_path):
    ref = ET.parse(ref_path).getroot()
    links = {}
    for l in ref.findall("link"):
        links.setdefault(l.get("name"), l)   # the reference declares r_sole twice; keep the first
    joints = {j.get("name"): j for j in ref.findall("joint")}
    children = {}
    for j in joints.values():
        children.setdefault(j.find("parent").get("link"), []).append(j)

    def subtree_inertia(link_name, R, p):
        """Inertia of link_name and all its descendants, in the frame (R, p) of the caller."""
        parts = []
        inert = inertial_of(links[link_name])
        if inert:
            m, c, I = inert
            parts.append((m, R @ c + p, R @ I @ R.T))
        for j in children.get(link_name, []):
            Rj, pj = origin_of(j)
            parts += subtree_inertia(j.find("child").get("link"), R @ Rj, R @ pj + p)
        return parts

    robot = ET.Element("robot", name="hrp4")
    robot.append(ET.Comment(" Written by assets/hrp4/make_urdf.py from the figures of a public HRP-4 URDF. "))

    def add_link(name, inertia=None, collisions=()):
        link = ET.SubElement(robot, "link", name=name)
        if inertia is not None:
            m, c, I = inertia
            inertial = ET.SubElement(link, "inertial")
            ET.SubElement(inertial, "origin", xyz=fmt(c), rpy="0 0 0")
            ET.SubElement(inertial, "mass", value=f"{m:.10g}")
            ET.SubElement(inertial, "inertia", ixx=f"{I[0,0]:.10g}", ixy=f"{I[0,1]:.10g}",
                          ixz=f"{I[0,2]:.10g}", iyy=f"{I[1,1]:.10g}", iyz=f"{I[1,2]:.10g}",
                          izz=f"{I[2,2]:.10g}")
        for name_, xyz, geom, attrs in collisions:
            col = ET.SubElement(link, "collision", name=name_)
            ET.SubElement(col, "origin", xyz=fmt(xyz), rpy="0 0 0")
            g = ET.SubElement(col, "geometry")
            ET.SubElement(g, geom, **attrs)
        return link

    def add_fixed(name, parent, child, xyz):
        j = ET.SubElement(robot, "joint", name=name, type="fixed")
        ET.SubElement(j, "parent", link=parent)
        ET.SubElement(j, "child", link=child)
        ET.SubElement(j, "origin", xyz=fmt(xyz), rpy="0 0 0")

    def capsule(prefix, z_top, z_bottom, radius):
        mid, length = 0.5 * (z_top + z_bottom), z_top - z_bottom
        return [(f"{prefix}_cylinder", (0, 0, mid), "cylinder", {"radius": f"{radius}", "length": f"{length}"}),
                (f"{prefix}_top", (0, 0, z_top), "sphere", {"radius": f"{radius}"}),
                (f"{prefix}_bottom", (0, 0, z_bottom), "sphere", {"radius": f"{radius}"})]

    add_link("body", inertial_of(links["body"]))
    add_link("imu")
    add_fixed("imu_joint", "body", "imu", origin_of(joints["AccelerometerJoint"])[1])
    for name in BODY_JOINTS:
        j = joints[name]
        child = j.find("child").get("link")
        if name.endswith("WRIST_R"):
            # Hands and fingers dropped: their mass is merged into the wrist link.
            parts = subtree_inertia(child, np.eye(3), np.zeros(3))
            inertia = combine(parts)
            collisions = ()
        elif name.endswith("HIP_P"):
            inertia = inertial_of(links[child])
            collisions = capsule("thigh", -0.06, -0.30, THIGH_RADIUS_M)
        elif name.endswith("KNEE_P"):
            inertia = inertial_of(links[child])
            collisions = capsule("shank", -0.05, -0.25, SHANK_RADIUS_M)
        else:
            inertia = inertial_of(links[child])
            collisions = ()
        add_link(child, inertia, collisions)
        out = ET.SubElement(robot, "joint", name=name, type="revolute")
        R, p = origin_of(j)
        o = j.find("origin")
        ET.SubElement(out, "origin", xyz=fmt(p), rpy=o.get("rpy") if o is not None else "0 0 0")
        ET.SubElement(out, "axis", xyz=j.find("axis").get("xyz"))
        ET.SubElement(out, "parent", link=j.find("parent").get("link"))
        ET.SubElement(out, "child", link=child)
        lim = j.find("limit").attrib
        ET.SubElement(out, "limit", lower=lim["lower"], upper=lim["upper"], effort=lim["effort"],
                      velocity=lim["velocity"])
        if name.endswith("ANKLE_R"):
            side = "r" if name.startswith("R") else "l"
            sensor = "RightFootForceSensor" if side == "r" else "LeftFootForceSensor"
            foot_ref = joints["R_FOOT" if side == "r" else "L_FOOT"].find("child").get("link")
            # The foot plate hangs below the 6-axis force sensor: a separate link so the sensor
            # measures what the ground does to it.
            add_link(f"{side}_foot", inertial_of(links[foot_ref]),
                     [("sole", (0, 0, -ANKLE_TO_SOLE_M + SOLE_THICKNESS_M / 2), "box",
                       {"size": fmt((2 * SOLE_HALF_LENGTH_M, 2 * SOLE_HALF_WIDTH_M, SOLE_THICKNESS_M))})])
            add_fixed(f"{sensor}Joint", child, f"{side}_foot", origin_of(joints[f"{sensor}Joint"])[1] * 0)
            add_link(sensor)
            add_fixed(f"{sensor}Frame", f"{side}_foot", sensor, origin_of(joints[f"{sensor}Joint"])[1])
            add_link(f"{side}_sole")
            add_fixed(f"{side}_sole_joint", f"{side}_foot", f"{side}_sole", (0, 0, -ANKLE_TO_SOLE_M))
    ET.indent(robot)
    ET.ElementTree(robot).write(out_path, encoding="unicode", xml_declaration=True)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
