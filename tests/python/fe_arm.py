"""A geometrically exact finite-element model of an arm configuration (the format of an arm
FMU's resources/arm.json), in Exudyn: each link a chain of planar ANCF cable elements
(Euler-Bernoulli, large rotations, axial stretch nearly rigid), clamped at its base to its hub,
revolute joints, hubs and payload rigid bodies, the joint torques as functions of time. It has
the geometric stiffening our assumed-modes model only adds on request, and no mode shapes to
choose: the reference the tests compare the FMUs against.

The coordinates follow docs/model-notes.md: frame i turns with link i's base tangent (the hub
clamped there), joint i+1's angle is measured from link i's tip tangent, a tip deflection is the
tip's y in its link's base frame."""

import math

import numpy as np
import exudyn as exu
from exudyn.beams import GenerateStraightLineANCFCable2D
from exudyn.utilities import (Cable2D, CoordinateConstraint, GenericJoint, LoadMassProportional,
                              LoadTorqueVector, MarkerBodyMass, MarkerBodyRigid, MarkerNodeCoordinate, MarkerNodePosition,
                              MarkerNodeRigid, NodePointGround, ObjectGround, RevoluteJoint2D,
                              RigidBodyInertia, SensorNode)

# Axial stiffness EA = AXIAL * EI / L^2: a slender link (depth/length 0.01 would give 1.2e5),
# stiff enough that stretch is negligible, soft enough for Newton.
AXIAL = 1e5


class Arm:
    """The FE model of `config` (a dict as in arm.json) with `elements` per flexible link (a
    rigid link is one rigid body), driven by
    `torques(t) -> [u_1 .. u_N]`. `spin`: instead of a torque, joint 1 follows the angle
    `spin(t)` (a hub too heavy to slow). `gravity`: the gravity vector [m/s2] in the base frame.
    The arm starts straight along the base frame's x axis, at rest."""

    def __init__(self, config, torques=None, elements=8, spin=None, gravity=(0.0, 0.0)):
        self.gravity = [gravity[0], gravity[1], 0.0]
        self.sc = exu.SystemContainer()
        mbs = self.mbs = self.sc.AddSystem()
        ground = mbs.AddObject(ObjectGround())
        links, hubs, payload = config["links"], config["hubs"], config["payload"]
        self.sensors = []
        x0, tip = 0.0, None  # tip: the previous link's tip as (position marker, rigid marker)
        for i, (link, hub) in enumerate(zip(links, hubs)):
            length, rho = link["length"], link["massPerLength"]
            if link.get("modes", 0) > 0:
                ei = link["EI"]
                cable = Cable2D(physicsMassPerLength=rho, physicsBendingStiffness=ei,
                                physicsAxialStiffness=AXIAL * ei / length ** 2, useReducedOrderIntegration=0)
                nodes = GenerateStraightLineANCFCable2D(mbs, [x0, 0, 0], [x0 + length, 0, 0], elements, cable,
                                                        massProportionalLoad=self.gravity)[0]
                base = mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[0]))
                base_point = mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[0]))
                end = (mbs.AddMarker(MarkerNodePosition(nodeNumber=nodes[-1])),
                       mbs.AddMarker(MarkerNodeRigid(nodeNumber=nodes[-1])))
                self.sensors.append((self._sensor(nodes[-1]), self._sensor(nodes[0])))
            else:
                # A rigid link: one rigid body (its mass and inertia about its centre).
                body = self._body([x0 + length / 2, 0, 0], rho * length, rho * length ** 3 / 12, rho * length)
                base = base_point = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body["bodyNumber"],
                                                                  localPosition=[-length / 2, 0, 0]))
                m = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body["bodyNumber"], localPosition=[length / 2, 0, 0]))
                end = (m, m)
                self.sensors.append(None)
            # The hub: a rigid body at the joint turning with the link's base tangent (none where
            # the joint has no hub: the link's base is then the joint's body). Joint 1's hub is
            # pinned: its mass moves nowhere.
            joint, m_hub = base_point, base
            if i == 0 or hub["mass"] > 0 or hub["inertia"] > 0:
                body = self._body([x0, 0, 0], 1.0 if i == 0 else hub["mass"], hub["inertia"], rho * length)
                m_hub = joint = mbs.AddMarker(MarkerBodyRigid(bodyNumber=body["bodyNumber"], localPosition=[0, 0, 0]))
                mbs.AddObject(GenericJoint(markerNumbers=[base, m_hub], constrainedAxes=[1, 1, 0, 0, 0, 1]))
                if i == 0 and spin is not None:
                    g = mbs.AddNode(NodePointGround(referenceCoordinates=[0, 0, 0]))
                    mbs.AddObject(CoordinateConstraint(
                        markerNumbers=[mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=g, coordinate=0)),
                                       mbs.AddMarker(MarkerNodeCoordinate(nodeNumber=body["nodeNumber"], coordinate=2))],
                        offset=0.0, offsetUserFunction=lambda mbs, t, item, offset: spin(t)))
            before = mbs.AddMarker(MarkerBodyRigid(bodyNumber=ground, localPosition=[0, 0, 0])) if tip is None else tip[0]
            mbs.AddObject(RevoluteJoint2D(markerNumbers=[before, joint]))
            if torques is not None and not (i == 0 and spin is not None):
                def on_hub(mbs, t, load, i=i):
                    return [0, 0, torques(t)[i]]

                def on_tip(mbs, t, load, i=i):
                    return [0, 0, -torques(t)[i]]
                mbs.AddLoad(LoadTorqueVector(markerNumber=m_hub, loadVector=[0, 0, 0], loadVectorUserFunction=on_hub))
                if tip is not None:
                    mbs.AddLoad(LoadTorqueVector(markerNumber=tip[1], loadVector=[0, 0, 0], loadVectorUserFunction=on_tip))
            x0 += length
            tip = end
        if payload["mass"] > 0 or payload["inertia"] > 0:
            body = self._body([x0, 0, 0], payload["mass"], payload["inertia"], links[-1]["massPerLength"] * links[-1]["length"])
            mbs.AddObject(GenericJoint(
                markerNumbers=[tip[1], mbs.AddMarker(MarkerBodyRigid(bodyNumber=body["bodyNumber"], localPosition=[0, 0, 0]))],
                constrainedAxes=[1, 1, 0, 0, 0, 1]))
        self.reference = [sum(l["length"] for l in links[:i]) for i in range(len(links) + 1)]
        mbs.Assemble()

    def _body(self, at, mass, inertia, scale):
        """A planar rigid body under gravity; a zero mass or inertia (a body that has only the
        other) becomes 1e-6 of the link's, which the constraints that carry it make immaterial."""
        body = self.mbs.CreateRigidBody(
            referencePosition=at, create2D=True, returnDict=True,
            inertia=RigidBodyInertia(mass=mass or 1e-6 * scale, inertiaTensor=np.diag([1, 1, inertia or 1e-6 * scale * 1e-2])))
        if mass and any(self.gravity):
            self.mbs.AddLoad(LoadMassProportional(markerNumber=self.mbs.AddMarker(MarkerBodyMass(bodyNumber=body["bodyNumber"])),
                                                  loadVector=self.gravity))
        return body

    def _sensor(self, node):
        return self.mbs.AddSensor(SensorNode(nodeNumber=node, storeInternal=True,
                                             outputVariableType=exu.OutputVariableType.Coordinates))

    def simulate(self, stop, step=1e-3):
        """Integrates to `stop` (generalised-alpha, spectral radius 0.9: its numerical damping is
        O((w h)^3) on the modes compared) and returns `(t, deflections)`, the tip deflection of
        every link in its base frame, one column per link."""
        s = exu.SimulationSettings()
        s.timeIntegration.numberOfSteps = int(round(stop / step))
        s.timeIntegration.endTime = stop
        s.timeIntegration.verboseMode = 0
        s.timeIntegration.generalizedAlpha.spectralRadius = 0.9
        # The residual [N] at which Newton stops even when the relative criterion cannot be
        # met (an arm at rest has nothing to be relative to).
        s.timeIntegration.newton.absoluteTolerance = 1e-8
        s.solutionSettings.writeSolutionToFile = False
        s.solutionSettings.sensorsWritePeriod = step
        s.displayStatistics = False
        self.mbs.SolveDynamic(s)
        columns, t = [], None
        for i, sensors in enumerate(self.sensors):
            if sensors is None:  # a rigid link
                columns.append(None)
                continue
            tip, base = sensors
            tip = self.mbs.GetSensorStoredData(tip)
            base = self.mbs.GetSensorStoredData(base)
            t = tip[:, 0]
            # Coordinates of an ANCF node: displacements of its position and of its slope
            # (reference slope (1, 0)). The tip relative to the base node, in the frame of the
            # base tangent (the clamp: the link's base frame).
            phi = np.arctan2(base[:, 4], 1.0 + base[:, 3])
            dx = self.reference[i + 1] - self.reference[i] + tip[:, 1] - base[:, 1]
            dy = tip[:, 2] - base[:, 2]
            columns.append(-np.sin(phi) * dx + np.cos(phi) * dy)
        return t, np.column_stack([np.zeros_like(t) if c is None else c for c in columns])


def frequency(t, w, after):
    """Mean frequency [Hz] of the oscillation of `w` about its mean after time `after`, from its
    upward zero crossings."""
    k = t > after
    t, w = t[k], w[k] - np.mean(w[k])
    z = np.where((w[:-1] < 0) & (w[1:] >= 0))[0]
    tz = t[z] - w[z] * (t[z + 1] - t[z]) / (w[z + 1] - w[z])
    return (len(tz) - 1) / (tz[-1] - tz[0])


def spin_up(rate, duration):
    """Angle of a smooth spin-up to `rate` over `duration` (rate (1 - cos(pi t / T)) / 2), then
    constant rate."""
    def angle(t):
        if t < duration:
            return rate * (t / 2 - duration / (2 * math.pi) * math.sin(math.pi * t / duration))
        return rate * (duration / 2 + t - duration)
    return angle
