// The ideal plant's sensor noise, one code for both engines: white Gaussian noise of the
// simulation.*_noise_* standard deviations added to an engine's noiseless reading, drawn from the
// world's seeded generator in one fixed order, so that a seed gives the same draws in Bullet and
// MuJoCo: the encoders (joint order), the left then the right ankle wrench (per axis: torque, then
// force), the IMU (per axis: gyro, then accelerometer), then the orientation error (three draws, a
// rotation vector applied in W). A channel of sigma 0 draws nothing; joint velocities get none.
#pragma once

#include <random>

#include "runner/config/PlantConfig.h"
#include "runner/sim/SimWorld.h"

namespace stairlab {

// Adds one reading's noise to `reading` in place. Allocates nothing.
void addIdealSensorNoise(const SensorNoiseConfig& noise, std::mt19937& rng, SensorReadings& reading);

}  // namespace stairlab
