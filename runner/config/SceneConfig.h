// A scene: flat ground, optionally a straight staircase along +x ending in a landing (the
// StairGeometry the footstep plan uses too), the physics engine and the contact model Bullet uses for it. Keys are
// sweep parameters (`scene.step_height_m=0.15`). The default is the paper's Airbus staircase.
#pragma once

#include <string>

#include "stabilizer/FieldInfo.h"
#include "stabilizer/FootstepPlan.h"

namespace stairlab {

struct SceneConfig : StairGeometry {
  double friction = 0.7;            // Coulomb coefficient between soles and the world
  double contact_stiffness = 3e5;   // N/m per contact point (soft contact)
  double contact_damping = 3e3;     // N s/m per contact point
  int solver_iterations = 10;
  // Unset in every file and override: derived from scene.engine and the plant
  // (ConvergedPhysicsRate.h, runner/experiment/SceneDerivation.cpp); 1 kHz is Bullet's.
  double physics_rate_hz = 1000.0;
  std::string engine = "bullet";  // physics engine: "bullet" or "mujoco" (runner/sim/SimWorld.h)
  // MuJoCo's ideal-plant servo: a position actuator of stiffness mujoco_servo_stiffness × the
  // joint's URDF effort, with joint damping making the same 1/s ratio as the ideal servo's
  // position gain, and a rotor inertia on every joint (README "Do the engines agree?": how these
  // were chosen). Contacts: critically damped, of time constant mujoco_contact_time_constant_s.
  double mujoco_servo_stiffness = 20.0;          // N m/rad per N m of effort limit
  double mujoco_armature_kg_m2 = 0.02;           // rotor inertia added to every joint
  int mujoco_solver_iterations = 100;
  double mujoco_contact_time_constant_s = 0.005;  // MuJoCo's solref time constant (its default is 0.02 s)
};

template <class V>
void visitFields(SceneConfig& c, V&& v) {
  visitFields(static_cast<StairGeometry&>(c), v);
  v("friction", c.friction, FieldInfo{"1", positive(2.0), "Coulomb friction coefficient between the soles and the world"});
  v("contact_stiffness", c.contact_stiffness, FieldInfo{"N/m", positive(1e9), "soft contact stiffness per contact point"});
  v("contact_damping", c.contact_damping, FieldInfo{"N·s/m", nonNegative(1e7), "soft contact damping per contact point"});
  v("solver_iterations", c.solver_iterations, FieldInfo{"1", interval(1, 1000), "Bullet constraint solver iterations per step"});
  v("physics_rate_hz", c.physics_rate_hz, FieldInfo{"Hz", interval(100.0, 20000.0),
              "physics steps per second; unset: derived from scene.engine and the plant (simulation.plant.model, "
              "ankle_flexibility), its converged rate in docs/findings/convergence.md (runner/config/ConvergedPhysicsRate.h)"});
  v("engine", c.engine, FieldInfo{"", oneOf("bullet|mujoco"), "physics engine: 'bullet' (contacts per point: the contact_* and solver_iterations keys) or 'mujoco' (the mujoco_* keys)"});
  v("mujoco_servo_stiffness", c.mujoco_servo_stiffness,
    FieldInfo{"1/rad", positive(1e4), "MuJoCo servo stiffness per N·m of the joint's effort limit (N·m/rad per N·m)"});
  v("mujoco_armature_kg_m2", c.mujoco_armature_kg_m2, FieldInfo{"kg·m^2", nonNegative(10.0), "MuJoCo armature (rotor inertia) of every joint"});
  v("mujoco_solver_iterations", c.mujoco_solver_iterations, FieldInfo{"1", interval(1, 1000), "MuJoCo Newton solver iterations per step"});
  v("mujoco_contact_time_constant_s", c.mujoco_contact_time_constant_s,
    FieldInfo{"s", positive(1.0), "MuJoCo contact softness: time constant of the critically damped contact (solref), at least 2 physics steps"});
}

}  // namespace stairlab
