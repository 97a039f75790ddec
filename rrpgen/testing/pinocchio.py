"""Independent models for the tests: Pinocchio built from the same DH rows or read from the same
URDF by Pinocchio's own parser, and finite differences.

Only the spec stage of rrpgen is used here (to read the YAML); kinematics and dynamics are
rebuilt from the DH rows with numpy and Pinocchio.  URDFs are read by ``pinocchio.buildModelFromXML``
alone, with joints off the chain locked by ``pinocchio.buildReducedModel``.
"""

from __future__ import annotations

from xml.etree import ElementTree

import numpy as np
import pinocchio as pin

from rrpgen.frontends.spec import RobotSpec


def _f(expr) -> float:
    return float(expr)


def _rx(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[1, 0, 0], [0, c, -s], [0, s, c]])


def _rz(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0], [s, c, 0], [0, 0, 1]])


def _se3(rotation: np.ndarray, translation) -> pin.SE3:
    return pin.SE3(np.asarray(rotation, float), np.asarray(translation, float))


class Pinocchio:
    """Numpy-style accessors for each dynamics quantity of a Pinocchio model with one
    coordinate per joint (continuous joints, nq = 2 in Pinocchio, take (cos q, sin q)); where mimic
    joints couple the joints (``coupling`` G and ``offsets`` o: the joint variables are G q + o),
    in the independent coordinates q: M = GᵀM G, g = Gᵀg, τ = Gᵀτ at the joints' G q̈, ..."""

    coupling: np.ndarray | None = None
    offsets: np.ndarray | None = None

    def configuration(self, q) -> np.ndarray:
        """Pinocchio's q of rrpgen's: a free flyer's seven entries as they are (the quaternion
        normalised), a continuous joint's angle as (cos, sin)."""
        floating = self.model.joints[1].shortname() == "JointModelFreeFlyer"
        q = np.asarray(q, float)
        base, q = (q[:7], q[7:]) if floating else (q[:0], q)
        q = self.joints(np.concatenate([np.zeros(6 * floating), q]), self.offsets)  # in v's indices
        result = np.empty(self.model.nq)
        for joint in self.model.joints[1:]:
            if joint.shortname() == "JointModelFreeFlyer":
                result[:7] = [*base[:3], *(base[3:] / np.linalg.norm(base[3:]))]
                continue
            angle = q[joint.idx_v]
            result[joint.idx_q:joint.idx_q + joint.nq] = [np.cos(angle), np.sin(angle)] if joint.nq == 2 else [angle]
        return result

    def joints(self, v, offsets=None) -> np.ndarray:
        """The joints' variables (or rates) of the coordinates' ``v``: G v (+ ``offsets``)."""
        v = np.asarray(v, float)
        if self.coupling is None:
            return v
        return self.coupling @ v + (0 if offsets is None else offsets)

    def forces(self, f) -> np.ndarray:
        """Gᵀ f: joint forces as generalized forces."""
        return f if self.coupling is None else self.coupling.T @ f

    def M(self, q):
        M = pin.crba(self.model, self.data, self.configuration(q)).copy()
        M = np.triu(M) + np.triu(M, 1).T
        return M if self.coupling is None else self.coupling.T @ M @ self.coupling

    def g(self, q):
        return self.forces(pin.computeGeneralizedGravity(self.model, self.data, self.configuration(q)).copy())

    def bias(self, q, qd):
        return self.forces(pin.nonLinearEffects(self.model, self.data, self.configuration(q), self.joints(qd)).copy())

    def Cqd(self, q, qd):
        return self.bias(q, qd) - self.g(q)

    def tau(self, q, qd, qdd):
        return self.forces(pin.rnea(self.model, self.data, self.configuration(q), self.joints(qd), self.joints(qdd)).copy())

    def qdd(self, q, qd, tau):
        if self.coupling is None:
            return pin.aba(self.model, self.data, self.configuration(q), *(np.asarray(v, float) for v in (qd, tau))).copy()
        return np.linalg.solve(self.M(q), np.asarray(tau, float) - self.bias(q, qd))

    def kinetic(self, q, qd):
        return float(pin.computeKineticEnergy(self.model, self.data, self.configuration(q), self.joints(qd)))

    def potential(self, q):
        return float(pin.computePotentialEnergy(self.model, self.data, self.configuration(q)))

    def christoffel(self, q, qd, step: float = 1e-6):
        """The Christoffel C(q, qd) from central differences of Pinocchio's M."""
        return christoffel(self.M, q, qd, step)


class PinocchioUrdf(Pinocchio):
    """Pinocchio's own reading of a URDF text, with the joints in ``lock`` held at their values
    (a mimic joint of a held joint is to be held too); a joint that mimics one of the model moves
    with it (its ``<mimic>`` read here, the coupling applied to Pinocchio's uncoupled model).

    Pinocchio's RNEA and ABA leave out the joint friction it reads from ``<dynamics damping
    friction>`` (``model.damping``, ``model.friction``); ``tau`` and ``qdd`` add it as
    damping q̇ + friction sign(q̇)."""

    def friction(self, qd):
        qd = self.joints(qd)
        return self.forces(self.model.damping * qd + self.model.friction * np.sign(qd))

    def tau(self, q, qd, qdd):
        return super().tau(q, qd, qdd) + self.friction(qd)

    def qdd(self, q, qd, tau):
        return super().qdd(q, qd, np.asarray(tau, float) - self.friction(qd))

    def __init__(self, text: str, lock: dict[str, float] | None = None, floating_base: bool = False):
        model = pin.buildModelFromXML(text, pin.JointModelFreeFlyer()) if floating_base else pin.buildModelFromXML(text)
        lock = lock or {}
        if lock:
            reference = pin.neutral(model)
            ids = []
            for name, value in lock.items():
                joint = model.joints[model.getJointId(name)]
                reference[joint.idx_q:joint.idx_q + joint.nq] = [np.cos(value), np.sin(value)] if joint.nq == 2 else [value]
                ids.append(model.getJointId(name))
            model = pin.buildReducedModel(model, ids, reference)
        self.model, self.data = model, model.createData()
        names = [name for name, joint in zip(model.names[1:], model.joints[1:]) if joint.shortname() != "JointModelFreeFlyer"]
        floating_base = floating_base or len(names) < model.njoints - 1  # the file's own floating joint
        mimic = {element.get("name"): element.find("mimic") for element in ElementTree.fromstring(text).findall("joint")}
        drivers = {}
        for name in names:
            multiplier, offset, driver = 1.0, 0.0, name
            while mimic.get(driver) is not None and mimic[driver].get("joint") in names:
                element = mimic[driver]
                offset += multiplier * float(element.get("offset", 0))
                multiplier *= float(element.get("multiplier", 1))
                driver = element.get("joint")
            drivers[name] = (driver, multiplier, offset)
        own = [name for name in names if drivers[name][0] == name]
        if len(own) < len(names):
            coupling = np.array([[drivers[name][1] * (drivers[name][0] == column) for column in own] for name in names])
            base = 6 * floating_base  # a floating base's velocities pass through the coupling
            self.coupling = np.block([[np.eye(base), np.zeros((base, len(own)))], [np.zeros((len(names), base)), coupling]])
            self.offsets = np.concatenate([np.zeros(base), [drivers[name][2] for name in names]])
        self.n = len(own)
        self.joint_names = tuple(own)


class PinocchioArm(Pinocchio):
    """A Pinocchio model of ``spec`` (a chain or a tree of DH rows, built here with numpy from the
    rows alone) with numpy-style accessors for each dynamics quantity; its world frame is
    Pinocchio's, with the spec's ``base`` placement (``self.base``) in the placement of each joint
    that hangs from the base, and the spec's gravity in the world; each of the spec's ``frames`` is
    an operational frame of that name (its placement after the row's DH link frame)."""

    def __init__(self, spec: RobotSpec):
        spec = spec.numeric()
        model = pin.Model()
        ids, bodies = [], []
        root = 0
        if spec.floating is not None:  # the free flyer, carrying the base's body
            mass, com, (xx, yy, zz, xy, xz, yz) = spec.floating
            root = model.addJoint(0, pin.JointModelFreeFlyer(), pin.SE3.Identity(), "root_joint")
            inertia = np.array([[_f(xx), _f(xy), _f(xz)], [_f(xy), _f(yy), _f(yz)], [_f(xz), _f(yz), _f(zz)]])
            model.appendBodyToJoint(root, pin.Inertia(_f(mass), np.array([_f(c) for c in com]), inertia), pin.SE3.Identity())
        xyz, rpy = spec.base
        self.base = _se3(pin.rpy.rpyToMatrix(*(_f(v) for v in rpy)), [_f(v) for v in xyz])
        for index, link in enumerate(spec.links):
            up = index - 1 if link.parent is None else link.parent
            previous = spec.links[up] if up >= 0 else None
            a, alpha, d, theta = (_f(v) for v in (link.a, link.alpha, link.d, link.theta))
            motion = _se3(_rz(theta), [0, 0, d])  # the constant part of Rz(theta) Tz(d)
            if spec.convention == "modified":  # a tree row: Rz(gamma) Tz(b) first (Khalil and Kleinfinger)
                tree = _se3(_rz(_f(link.gamma)), [0, 0, 0]) * _se3(np.eye(3), [0, 0, _f(link.b)])
                placement = tree * _se3(_rx(alpha), [0, 0, 0]) * _se3(np.eye(3), [a, 0, 0]) * motion
                body = pin.SE3.Identity()
            else:
                before = pin.SE3.Identity() if previous is None else (
                    _se3(np.eye(3), [_f(previous.a), 0, 0]) * _se3(_rx(_f(previous.alpha)), [0, 0, 0]))
                if link.placement is not None:
                    xyz, rpy = ([_f(v) for v in part] for part in link.placement)
                    before = before * _se3(pin.rpy.rpyToMatrix(*rpy), xyz)
                placement = before * motion
                body = _se3(np.eye(3), [a, 0, 0]) * _se3(_rx(alpha), [0, 0, 0])
            if previous is None:
                placement = self.base * placement
            joint = pin.JointModelRZ() if link.joint == "revolute" else pin.JointModelPZ()
            parent = model.addJoint(ids[up] if up >= 0 else root, joint, placement, link.name)
            ids.append(parent)
            xx, yy, zz, xy, xz, yz = (_f(v) for v in link.inertia)
            inertia = np.array([[xx, xy, xz], [xy, yy, yz], [xz, yz, zz]])
            model.appendBodyToJoint(parent, pin.Inertia(_f(link.mass), np.array([_f(c) for c in link.com]), inertia), body)
            bodies.append(body)
        for name, index, (xyz, rpy) in spec.frames:
            placement = bodies[index] * _se3(pin.rpy.rpyToMatrix(*(_f(v) for v in rpy)), [_f(v) for v in xyz])
            model.addFrame(pin.Frame(name, ids[index], placement, pin.FrameType.OP_FRAME))
        model.gravity.linear = np.array([_f(g) for g in spec.gravity])
        self.model, self.data, self.n = model, model.createData(), spec.n


def christoffel(mass_matrix, q, qd, step: float = 1e-6) -> np.ndarray:
    """C_ij = Σ_k ½ (∂M_ij/∂q_k + ∂M_ik/∂q_j - ∂M_jk/∂q_i) qd_k, derivatives by central differences."""
    q = np.asarray(q, float)
    n = q.size
    dM = np.empty((n, n, n))  # dM[k] = ∂M/∂q_k
    for k in range(n):
        e = np.zeros(n)
        e[k] = step
        dM[k] = (mass_matrix(q + e) - mass_matrix(q - e)) / (2 * step)
    gamma = 0.5 * (np.einsum("kij->ijk", dM) + np.einsum("jik->ijk", dM) - np.einsum("ijk->ijk", dM))
    return gamma @ np.asarray(qd, float)
