#include "runner/sim/MujocoWorld.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <stdexcept>

#include <mujoco/mujoco.h>

#include "runner/sim/ContactSums.h"
#include "runner/sim/SceneGeometry.h"
#include "stabilizer/Pendulum.h"

namespace stairlab {
namespace {

// Shortest text that reads back to the same double, so that the compiled model holds the URDF's
// numbers exactly.
std::string num(double x) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, x).ptr;
  return std::string(buffer, end);
}
std::string vec(const Eigen::Vector3d& v) { return num(v.x()) + " " + num(v.y()) + " " + num(v.z()); }
std::string quat(const Eigen::Matrix3d& R) {
  const Eigen::Quaterniond q(R);
  return num(q.w()) + " " + num(q.x()) + " " + num(q.y()) + " " + num(q.z());
}
std::string pose(const Eigen::Isometry3d& X) {
  return "pos=\"" + vec(X.translation()) + "\" quat=\"" + quat(X.linear()) + "\"";
}

// How the MJCF's servos and feet are built: the servo's stiffness-to-damping ratio [1/s] and, for
// the realistic plant's flexible ankles, the bush (nullptr: rigid feet) and the physics step.
struct MjcfPlant {
  double servo_stiffness_per_effort_1_rad = 20.0;  // actuator kp per N·m of URDF effort
  double servo_ratio_1_s = 100.0;
  const AnkleFlexibilityConfig* bush = nullptr;
  double dt_s = 0.0;
};

// The MJCF's bounds on contacts and constraint rows per step (buildMjcf).
constexpr int kMaxContacts = 80;
constexpr int kMaxConstraintRows = 400;

std::string colliderName(int collision) { return "collider_" + std::to_string(collision); }

// The robot's part of the MJCF: body `b` and its subtree. Geoms collide with the world only
// (contype 1, conaffinity 0; the world's are the reverse), through the pairs of scenePairs; their
// indices in model.collisions are appended to `colliders` in the order written.
void writeBody(const RobotModel& model, int b, const SceneConfig& scene, const MjcfPlant& plant, std::string& xml,
               std::vector<int>& colliders) {
  const RobotModel::Body& body = model.bodies[b];
  xml += "<body name=\"" + body.name + "\" " + pose(b == 0 ? Eigen::Isometry3d::Identity() : body.X_parent_body) + ">\n";
  if (b == 0) xml += "<freejoint name=\"root\"/>\n";
  if (body.joint >= 0) {
    const RobotModel::Joint& joint = model.joints[body.joint];
    // Joint damping is the servo's velocity gain (implicit in MuJoCo's Euler step); the position
    // gain of the actuator is servo_ratio_1_s times it (the ideal servo's servo_position_gain / dt,
    // the realistic one's servo_position_gain_1_s).
    const double kp = plant.servo_stiffness_per_effort_1_rad * joint.effort_limit_nm;
    const double damping = kp / plant.servo_ratio_1_s;
    xml += "<joint name=\"" + joint.name + "\" type=\"hinge\" axis=\"" + vec(body.axis) + "\" limited=\"true\" range=\"" +
           num(joint.lower_rad) + " " + num(joint.upper_rad) + "\" damping=\"" + num(damping) + "\" armature=\"" +
           num(scene.mujoco_armature_kg_m2) + "\"/>\n";
  }
  if (plant.bush != nullptr && (body.name == "l_foot" || body.name == "r_foot")) {
    // The ankle bush: three passive hinges about the foot's (sole) axes at the ankle-to-foot joint,
    // spring and damper per axis, roll and pitch before yaw. MuJoCo 2.2's Euler step integrates
    // joint damping implicitly ((M + dt D) in the acceleration solve) and the spring explicitly;
    // the implicit law's damper D + K dt makes the pair backward Euler (AnkleFlexibility.h):
    // (M + dt (D + K dt)) v⁺ = M v + dt (f − K θ), i.e. the torque −K θ⁺ − D v⁺.
    const AnkleFlexibilityConfig& k = *plant.bush;
    const double stiffness[3] = {k.ankle_roll_stiffness_nm_rad, k.ankle_pitch_stiffness_nm_rad, k.ankle_yaw_stiffness_nm_rad};
    const double damping[3] = {k.ankle_roll_damping_nms_rad, k.ankle_pitch_damping_nms_rad, k.ankle_yaw_damping_nms_rad};
    const char* axis[3] = {"1 0 0", "0 1 0", "0 0 1"};
    for (int i = 0; i < 3; ++i)
      xml += "<joint name=\"" + body.name + "_bush_" + std::to_string(i) + "\" type=\"hinge\" axis=\"" + axis[i] +
             "\" limited=\"false\" stiffness=\"" + num(stiffness[i]) + "\" damping=\"" +
             num(implicitBushDamping_nms_rad(stiffness[i], damping[i], plant.dt_s,
                                            resolvedAnkleIntegration(k.ankle_integration, true))) + "\"/>\n";
  }
  const Eigen::Matrix3d& I = body.inertia_com_B;
  xml += "<inertial pos=\"" + vec(body.com_B) + "\" mass=\"" + num(std::max(body.mass_kg, 1e-6)) + "\" fullinertia=\"" +
         num(I(0, 0)) + " " + num(I(1, 1)) + " " + num(I(2, 2)) + " " + num(I(0, 1)) + " " + num(I(0, 2)) + " " +
         num(I(1, 2)) + "\"/>\n";
  for (int i = 0; i < static_cast<int>(model.collisions.size()); ++i) {
    const CollisionShape& c = model.collisions[i];
    if (c.body != b) continue;
    colliders.push_back(i);
    std::string geom = "<geom name=\"" + colliderName(i) + "\" " + pose(c.X_body_shape) + " contype=\"1\" conaffinity=\"0\" friction=\"" +
                       num(scene.friction) + " 0 0\" ";
    switch (c.type) {
      case CollisionShape::Type::kBox: geom += "type=\"box\" size=\"" + vec(0.5 * c.box_size_m) + "\""; break;
      case CollisionShape::Type::kSphere: geom += "type=\"sphere\" size=\"" + num(c.radius_m) + "\""; break;
      case CollisionShape::Type::kCylinder:
        geom += "type=\"cylinder\" size=\"" + num(c.radius_m) + " " + num(0.5 * c.length_m) + "\"";
        break;
    }
    xml += geom + "/>\n";
  }
  for (const RobotModel::Frame& f : model.frames)
    if (f.body == b && (f.name == "LeftFootForceSensor" || f.name == "RightFootForceSensor" || f.name == "imu"))
      xml += "<site name=\"" + f.name + "\" " + pose(f.X_body_frame) + "/>\n";
  for (int child = 1; child < static_cast<int>(model.bodies.size()); ++child)
    if (model.bodies[child].parent == b) writeBody(model, child, scene, plant, xml, colliders);
  xml += "</body>\n";
}

// The MJCF's contact pairs: each scene box with each robot collider, the only pairs the contype
// and conaffinity bits let collide, listed so that MuJoCo skips its broad phase (option collision
// "predefined"; 3 % of the paper run's instructions) and in the order that broad phase found them
// (per robot body, box, then the body's colliders), with the parameters MuJoCo would have mixed
// from the two geoms (condim 3, friction "f f 0 0 0", the default class's solref).
std::string scenePairs(const RobotModel& model, size_t num_boxes, const std::vector<int>& colliders,
                       const SceneConfig& scene) {
  std::string xml = "<contact>\n";
  const std::string params = "condim=\"3\" friction=\"" + num(scene.friction) + " " + num(scene.friction) +
                             " 0 0 0\" solref=\"" + num(scene.mujoco_contact_time_constant_s) + " 1\"";
  // colliders are in the order written, body by body (depth first, as MuJoCo numbers bodies).
  size_t first = 0;
  while (first < colliders.size()) {
    const int body = model.collisions[colliders[first]].body;
    size_t end = first;
    while (end < colliders.size() && model.collisions[colliders[end]].body == body) ++end;
    for (size_t k = 0; k < num_boxes; ++k)
      for (size_t g = first; g < end; ++g)
        xml += "<pair geom1=\"scene_box_" + std::to_string(k) + "\" geom2=\"" + colliderName(colliders[g]) + "\" " +
               params + "/>\n";
    first = end;
  }
  return xml + "</contact>\n";
}

std::string buildMjcf(const RobotModel& model, const SceneConfig& scene, const MjcfPlant& plant, double dt) {
  std::string xml = "<mujoco model=\"stairlab\">\n";
  xml += "<compiler angle=\"radian\" inertiafromgeom=\"false\" boundmass=\"0\" boundinertia=\"0\"/>\n";
  xml += "<option timestep=\"" + num(dt) + "\" gravity=\"0 0 " + num(-kGravity_mps2) +
         "\" integrator=\"Euler\" solver=\"Newton\" cone=\"pyramidal\" collision=\"predefined\" iterations=\"" +
         std::to_string(scene.mujoco_solver_iterations) + "\"/>\n";
  // MuJoCo 2.2 sizes its arena from these bounds (about 5 njmax² numbers, all zeroed when the
  // data are made: 43 MB at njmax 1000, 7.8 MB at 400), and the paper climb uses at most 8 contacts
  // and 32 rows. 80 contacts of 4 pyramidal rows plus every joint limit fit in 400 rows; a step
  // that needs more is reported as a divergence (MujocoWorld::advance), not run on without them.
  xml += "<size njmax=\"" + std::to_string(kMaxConstraintRows) + "\" nconmax=\"" + std::to_string(kMaxContacts) + "\"/>\n";
  xml += "<default><geom solref=\"" + num(scene.mujoco_contact_time_constant_s) + " 1\"/></default>\n";
  xml += "<worldbody>\n";
  const std::vector<SceneBox> boxes = sceneBoxes(scene);
  for (size_t k = 0; k < boxes.size(); ++k)
    xml += "<geom name=\"scene_box_" + std::to_string(k) + "\" type=\"box\" size=\"" + vec(boxes[k].half_extents_m) +
           "\" pos=\"" + vec(boxes[k].centre_W) + "\" contype=\"0\" conaffinity=\"1\" friction=\"" + num(scene.friction) +
           " 0 0\"/>\n";
  std::vector<int> colliders;
  writeBody(model, 0, scene, plant, xml, colliders);
  xml += "</worldbody>\n";
  xml += scenePairs(model, boxes.size(), colliders, scene);
  xml += "<actuator>\n";
  for (const RobotModel::Joint& joint : model.joints) {
    const double kp = plant.servo_stiffness_per_effort_1_rad * joint.effort_limit_nm;
    xml += "<position name=\"" + joint.name + "\" joint=\"" + joint.name + "\" kp=\"" + num(kp) +
           "\" ctrllimited=\"true\" ctrlrange=\"" + num(joint.lower_rad) + " " + num(joint.upper_rad) +
           "\" forcelimited=\"true\" forcerange=\"" + num(-joint.effort_limit_nm) + " " + num(joint.effort_limit_nm) +
           "\"/>\n";
  }
  xml += "</actuator>\n<sensor>\n";
  for (const char* site : {"LeftFootForceSensor", "RightFootForceSensor"}) {
    xml += std::string("<force name=\"") + site + "_force\" site=\"" + site + "\"/>\n";
    xml += std::string("<torque name=\"") + site + "_torque\" site=\"" + site + "\"/>\n";
  }
  xml += "<gyro name=\"imu_gyro\" site=\"imu\"/>\n<accelerometer name=\"imu_accel\" site=\"imu\"/>\n";
  xml += "</sensor>\n</mujoco>\n";
  return xml;
}

Eigen::Isometry3d poseOf(const mjtNum* xpos, const mjtNum* xmat) {
  Eigen::Isometry3d X = Eigen::Isometry3d::Identity();
  X.translation() = Eigen::Vector3d(xpos[0], xpos[1], xpos[2]);
  X.linear() = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(xmat);
  return X;
}

// The servos and feet of `plant` as the MJCF builds them.
MjcfPlant mjcfPlant(const SceneConfig& scene, const PlantConfig& plant, const ServoConfig& ideal_servo, double dt) {
  const bool realistic = plant.model == PlantModel::kRealistic;
  MjcfPlant p;
  p.servo_stiffness_per_effort_1_rad = scene.mujoco_servo_stiffness;
  p.servo_ratio_1_s = realistic ? plant.servo.servo_position_gain_1_s : ideal_servo.servo_position_gain / dt;
  if (realistic && plant.servo.servo_law == ServoLaw::kTorquePd) {
    // The realistic plant's torque-level PD (ServoModel.h): K = effort / saturation error, D = K T_d,
    // as MuJoCo's position actuator (spring) and the joint's damping (implicit).
    p.servo_stiffness_per_effort_1_rad = 1.0 / plant.servo.pd_saturation_error_rad;
    p.servo_ratio_1_s = 1.0 / plant.servo.pd_damping_time_s;
  }
  if (realistic && plant.ankle.ankle_flexibility) p.bush = &plant.ankle;
  p.dt_s = dt;
  return p;
}

// MuJoCo's compiled model of `mjcf`, through its virtual file system. Throws std::runtime_error
// naming `urdf_path` when MuJoCo refuses it.
mjModel* compileMjcf(const std::string& mjcf, const std::string& urdf_path) {
  auto vfs = std::make_unique<mjVFS>();
  mj_defaultVFS(vfs.get());
  const char* file = "stairlab.xml";
  if (mj_makeEmptyFileVFS(vfs.get(), file, static_cast<int>(mjcf.size())) != 0)
    throw std::runtime_error(urdf_path + ": cannot hold the generated MJCF in MuJoCo's virtual file system");
  std::memcpy(vfs->filedata[mj_findFileVFS(vfs.get(), file)], mjcf.data(), mjcf.size());
  char error[1000] = "";
  mjModel* m = mj_loadXML(file, vfs.get(), error, sizeof error);
  mj_deleteVFS(vfs.get());
  if (m == nullptr) throw std::runtime_error(urdf_path + ": MuJoCo refused the generated model: " + error);
  return m;
}

}  // namespace

struct MujocoWorld::Impl {
  ~Impl() {
    if (d) mj_deleteData(d);
    if (m) mj_deleteModel(m);
  }
  // The ids and addresses below, looked up by the names the MJCF gave them.
  void findIds(const RobotModel& model, bool has_bush);

  mjModel* m = nullptr;
  mjData* d = nullptr;
  std::vector<int> body_id;        // sim body -> MuJoCo body
  std::vector<int> sim_body_of;    // MuJoCo body -> sim body (-1: the world)
  std::vector<int> joint_qpos;     // joint -> qpos address
  std::vector<int> joint_dof;      // joint -> dof address
  std::vector<int> actuator;       // joint -> actuator id
  int left_force_adr = -1, left_torque_adr = -1, right_force_adr = -1, right_torque_adr = -1;
  int gyro_adr = -1, accel_adr = -1;
  int bush_qpos[2][3] = {}, bush_dof[2][3] = {};  // realistic plant's bush hinges [left, right][roll, pitch, yaw]
  bool diverged = false;
};

void MujocoWorld::Impl::findIds(const RobotModel& model, bool has_bush) {
  const int num_bodies = static_cast<int>(model.bodies.size());
  sim_body_of.assign(m->nbody, -1);
  for (int b = 0; b < num_bodies; ++b) {
    const int id = mj_name2id(m, mjOBJ_BODY, model.bodies[b].name.c_str());
    body_id.push_back(id);
    sim_body_of[id] = b;
  }
  for (const auto& joint : model.joints) {
    const int id = mj_name2id(m, mjOBJ_JOINT, joint.name.c_str());
    joint_qpos.push_back(m->jnt_qposadr[id]);
    joint_dof.push_back(m->jnt_dofadr[id]);
    actuator.push_back(mj_name2id(m, mjOBJ_ACTUATOR, joint.name.c_str()));
  }
  auto sensorAdr = [&](const char* name) { return m->sensor_adr[mj_name2id(m, mjOBJ_SENSOR, name)]; };
  left_force_adr = sensorAdr("LeftFootForceSensor_force");
  left_torque_adr = sensorAdr("LeftFootForceSensor_torque");
  right_force_adr = sensorAdr("RightFootForceSensor_force");
  right_torque_adr = sensorAdr("RightFootForceSensor_torque");
  gyro_adr = sensorAdr("imu_gyro");
  accel_adr = sensorAdr("imu_accel");
  if (!has_bush) return;
  for (int side = 0; side < 2; ++side)
    for (int i = 0; i < 3; ++i) {
      const std::string name = std::string(side == 0 ? "l_foot" : "r_foot") + "_bush_" + std::to_string(i);
      const int id = mj_name2id(m, mjOBJ_JOINT, name.c_str());
      bush_qpos[side][i] = m->jnt_qposadr[id];
      bush_dof[side][i] = m->jnt_dofadr[id];
    }
}

MujocoWorld::MujocoWorld(const std::string& urdf_path, const SceneConfig& scene, const SensorNoiseConfig& noise,
                         const ServoConfig& servo, const std::vector<std::pair<std::string, double>>& locked_joints,
                         const PlantConfig& plant)
    : SimWorldBase(urdf_path, scene, noise, servo, locked_joints, plant), impl_(std::make_unique<Impl>()) {
  Impl& w = *impl_;
  for (const auto& b : sim_model_.bodies)
    if (!(b.mass_kg > 0.0) || !std::isfinite(b.mass_kg))
      throw std::runtime_error(urdf_path + ": link '" + b.name + "': expected a positive mass");
  mjcf_ = buildMjcf(sim_model_, scene_, mjcfPlant(scene_, plant_, servo_, dt_), dt_);
  w.m = compileMjcf(mjcf_, urdf_path);
  w.d = mj_makeData(w.m);
  w.findIds(sim_model_, flexibleAnkles());
  reset(Configuration(sim_model_));
}

MujocoWorld::~MujocoWorld() = default;

void MujocoWorld::setConfiguration(const Configuration& q) {
  Impl& w = *impl_;
  const Eigen::Quaterniond r = q.base_orientation_W.normalized();
  mjtNum* qpos = w.d->qpos;
  for (int i = 0; i < 3; ++i) qpos[i] = q.base_position_W[i];
  qpos[3] = r.w();
  qpos[4] = r.x();
  qpos[5] = r.y();
  qpos[6] = r.z();
  for (int j = 0; j < sim_model_.numJoints(); ++j) qpos[w.joint_qpos[j]] = q.joints_rad[j];
  mju_zero(w.d->qvel, w.m->nv);
  mj_forward(w.m, w.d);
}

// MuJoCo's state back to the model's defaults (the configuration and the targets follow).
void MujocoWorld::restartEngine() {
  mj_resetData(impl_->m, impl_->d);
  impl_->diverged = false;
}

void MujocoWorld::applyServoTargets(const Eigen::VectorXd& targets_rad) {
  Impl& w = *impl_;
  for (int j = 0; j < sim_model_.numJoints(); ++j) w.d->ctrl[w.actuator[j]] = targets_rad[j];
}

void MujocoWorld::advance() {
  Impl& w = *impl_;
  mju_zero(w.d->xfrc_applied, 6 * w.m->nbody);
  forEachActivePush([&](const Push& p, int b) {
    mjtNum* f = w.d->xfrc_applied + 6 * w.body_id[b];
    f[0] += p.force_x_n;
    f[1] += p.force_y_n;
    f[2] += p.force_z_n;
  });
  const int bad_before = w.d->warning[mjWARN_BADQACC].number;
  const int full_before = w.d->warning[mjWARN_CONTACTFULL].number + w.d->warning[mjWARN_CNSTRFULL].number;
  mj_step(w.m, w.d);
  // MuJoCo resets the state of a diverged simulation; the run reports it as a divergence instead.
  if (w.d->warning[mjWARN_BADQACC].number != bad_before) w.diverged = true;
  // MuJoCo drops the contacts or rows beyond the MJCF's bounds and steps on without them.
  if (w.d->warning[mjWARN_CONTACTFULL].number + w.d->warning[mjWARN_CNSTRFULL].number != full_before) w.diverged = true;
}

// As BulletWorld's: the foot's rotation from its rest pose on the ankle, as a rotation vector.
Eigen::Vector3d MujocoWorld::ankleDeflection(bool left) const {
  if (!flexibleAnkles()) return Eigen::Vector3d::Zero();
  return footRotationFromRest(frames_.footBody(left));
}

// The hinges' spring and damper torques per axis as MuJoCo applied them over the last step.
// Explicit: its passive force, −K θ − D θ̇ at the step's start. Implicit: −K θ − (D + K dt) θ̇⁺ with
// θ̇⁺ the step's end velocity, which is −K θ⁺ − D θ̇⁺ at the end-of-step state (θ⁺ = θ + dt θ̇⁺ in
// the Euler step), so it is read from the state.
Eigen::Vector3d MujocoWorld::ankleBushTorque(bool left) const {
  if (!flexibleAnkles()) return Eigen::Vector3d::Zero();
  const Impl& w = *impl_;
  const int side = left ? 0 : 1;
  Eigen::Vector3d torque;
  if (resolvedAnkleIntegration(plant_.ankle.ankle_integration, true) == AnkleIntegration::kExplicit) {
    for (int i = 0; i < 3; ++i) torque[i] = w.d->qfrc_passive[w.bush_dof[side][i]];
    return torque;
  }
  const AnkleFlexibilityConfig& k = plant_.ankle;
  const Eigen::Vector3d stiffness(k.ankle_roll_stiffness_nm_rad, k.ankle_pitch_stiffness_nm_rad, k.ankle_yaw_stiffness_nm_rad);
  const Eigen::Vector3d damping(k.ankle_roll_damping_nms_rad, k.ankle_pitch_damping_nms_rad, k.ankle_yaw_damping_nms_rad);
  for (int i = 0; i < 3; ++i)
    torque[i] = -stiffness[i] * w.d->qpos[w.bush_qpos[side][i]] - damping[i] * w.d->qvel[w.bush_dof[side][i]];
  return torque;
}

void MujocoWorld::readConfiguration(Configuration& q) const {
  const Impl& w = *impl_;
  const mjtNum* qpos = w.d->qpos;
  q.base_position_W = Eigen::Vector3d(qpos[0], qpos[1], qpos[2]);
  q.base_orientation_W = Eigen::Quaterniond(qpos[3], qpos[4], qpos[5], qpos[6]).normalized();
  for (int j = 0; j < sim_model_.numJoints(); ++j) q.joints_rad[j] = qpos[w.joint_qpos[j]];
}

Eigen::Isometry3d MujocoWorld::bodyPose(int sim_body) const {
  const Impl& w = *impl_;
  const int id = w.body_id[sim_body];
  return poseOf(w.d->xpos + 3 * id, w.d->xmat + 9 * id);
}

double MujocoWorld::engineMass_kg() const {
  const mjModel* m = impl_->m;
  double mass = 0.0;
  for (int b = 1; b < m->nbody; ++b) mass += m->body_mass[b];
  return mass;
}

Eigen::Vector3d MujocoWorld::engineCom_W() const {
  const mjtNum* c = impl_->d->subtree_com + 3 * impl_->body_id[0];
  return {c[0], c[1], c[2]};
}

void MujocoWorld::refresh() {
  refreshTruth();
  if (realistic()) {
    readSensors(fresh_);
    publishRealisticReadings();
    return;
  }
  readSensors(sensors_);
  publishIdealReadings();
  // The ideal plant's accelerometer at time 0 reads gravity without its noise (as it always has:
  // the stored ideal-plant runs with simulation.accelerometer_noise_m_s2 depend on it).
  if (time_s_ <= 0.0) sensors_.imu_linear_acceleration = restingImuAcceleration();
}

// Contacts, sensors and accelerations after mj_step are those of the step's start (its
// mj_forward), the forces that acted over the step, as Bullet's impulses over its last step.
void MujocoWorld::refreshTruth() {
  Impl& w = *impl_;
  const mjModel* m = w.m;
  const mjData* d = w.d;
  const Eigen::Isometry3d X_W_root = bodyPose(0);
  truth_.base_position_W = w.diverged ? Eigen::Vector3d::Constant(std::nan("")) : Eigen::Vector3d(X_W_root.translation());
  truth_.base_orientation_W = Eigen::Quaterniond(X_W_root.linear());
  // Free joint velocity: linear velocity of the root origin in W, angular velocity in the root frame.
  truth_.base_velocity_W = Eigen::Vector3d(d->qvel[0], d->qvel[1], d->qvel[2]);
  truth_.base_angular_velocity_W = X_W_root.linear() * Eigen::Vector3d(d->qvel[3], d->qvel[4], d->qvel[5]);

  const Eigen::Vector3d left_sole_W = framePose(frames_.left_sole_frame).translation();
  const Eigen::Vector3d right_sole_W = framePose(frames_.right_sole_frame).translation();
  clearContacts(truth_);
  for (int i = 0; i < d->ncon; ++i) {
    const mjContact& c = d->contact[i];
    const int body1 = w.sim_body_of[m->geom_bodyid[c.geom1]];
    const int body2 = w.sim_body_of[m->geom_bodyid[c.geom2]];
    const bool robot_is_2 = body2 >= 0;
    const int sim_body = robot_is_2 ? body2 : body1;
    if (sim_body < 0) continue;
    mjtNum f[6];
    mj_contactForce(m, d, i, f);
    // The contact frame's rows are the normal (from geom1 to geom2) and two tangents; f is the
    // force of geom1 on geom2 in that frame.
    const Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>> frame(c.frame);
    Eigen::Vector3d force = frame.transpose() * Eigen::Vector3d(f[0], f[1], f[2]);
    if (!robot_is_2) force = -force;
    addContact(truth_, sim_model_, frames_, left_sole_W, right_sole_W, sim_body, Eigen::Vector3d(c.pos[0], c.pos[1], c.pos[2]),
               force);
  }
  // The servo's torque is its spring (the actuator) plus its damper (the joint's damping).
  for (int j = 0; j < sim_model_.numJoints(); ++j)
    truth_.joint_torques_nm[j] = d->qfrc_actuator[w.joint_dof[j]] + d->qfrc_passive[w.joint_dof[j]];
}

// Ankle sensors: MuJoCo's force/torque sensor at a site reports, in the site frame, the wrench of
// the parent (the ankle, or the bush above the foot) on the site's body (the foot) about the site,
// including the foot's own weight and inertia. The project's reading is the ground's wrench on the
// foot minus its inertial force, with the static weight of the foot removed: the negative of
// MuJoCo's plus the foot's weight, moved to the sensor frame on the ankle side (with a bush, the
// frame above it, as BulletWorld's realistic sensor; with rigid feet the two coincide).
Vector6d MujocoWorld::ankleReading(bool left) const {
  const Impl& w = *impl_;
  const mjData* d = w.d;
  const int foot_body = frames_.footBody(left);
  const int sensor_frame = frames_.sensorFrame(left);
  const int force_adr = left ? w.left_force_adr : w.right_force_adr;
  const int torque_adr = left ? w.left_torque_adr : w.right_torque_adr;
  const auto& foot = sim_model_.bodies[foot_body];
  const Eigen::Isometry3d X_W_foot = bodyPose(foot_body);
  const Eigen::Isometry3d X_W_site = X_W_foot * sim_model_.frames[sensor_frame].X_body_frame;
  const Eigen::Isometry3d X_W_sensor = bodyPose(foot.parent) * foot.X_parent_body * sim_model_.frames[sensor_frame].X_body_frame;
  const Eigen::Vector3d weight_W(0.0, 0.0, foot.mass_kg * kGravity_mps2);
  const Eigen::Vector3d com_W = X_W_foot * foot.com_B;
  const Eigen::Vector3d force_W =
      -(X_W_site.linear() * Eigen::Vector3d(d->sensordata[force_adr], d->sensordata[force_adr + 1], d->sensordata[force_adr + 2])) +
      weight_W;
  const Eigen::Vector3d torque_site_W =
      -(X_W_site.linear() * Eigen::Vector3d(d->sensordata[torque_adr], d->sensordata[torque_adr + 1], d->sensordata[torque_adr + 2])) +
      (com_W - X_W_site.translation()).cross(weight_W);
  const Eigen::Vector3d torque_W = torque_site_W + (X_W_site.translation() - X_W_sensor.translation()).cross(force_W);
  Vector6d wrench;
  wrench.head<3>() = X_W_sensor.linear().transpose() * torque_W;
  wrench.tail<3>() = X_W_sensor.linear().transpose() * force_W;
  return wrench;
}

// Gravity's proper acceleration in the IMU frame: what the accelerometer reads at rest.
Eigen::Vector3d MujocoWorld::restingImuAcceleration() const {
  return framePose(frames_.imu_frame).linear().transpose() * Eigen::Vector3d(0, 0, kGravity_mps2);
}

// Encoders, ankle sensors (ankleReading) and MuJoCo's gyro and accelerometer at the IMU site; at
// time 0, before any step, the accelerometer reads the robot at rest.
void MujocoWorld::readSensors(SensorReadings& r) const {
  const Impl& w = *impl_;
  const mjData* d = w.d;
  for (int j = 0; j < sim_model_.numJoints(); ++j) {
    r.joint_positions_rad[j] = d->qpos[w.joint_qpos[j]];
    r.joint_velocities_rad_s[j] = d->qvel[w.joint_dof[j]];
  }
  r.left_ankle_wrench = ankleReading(true);
  r.right_ankle_wrench = ankleReading(false);
  r.imu_linear_acceleration = time_s_ <= 0.0 ? restingImuAcceleration()
                                             : Eigen::Vector3d(d->sensordata[w.accel_adr], d->sensordata[w.accel_adr + 1],
                                                               d->sensordata[w.accel_adr + 2]);
  r.imu_angular_velocity = Eigen::Vector3d(d->sensordata[w.gyro_adr], d->sensordata[w.gyro_adr + 1], d->sensordata[w.gyro_adr + 2]);
  r.imu_orientation_W = Eigen::Quaterniond(framePose(frames_.imu_frame).linear());
}

}  // namespace stairlab
