# Flat ground, with the Bullet contact model that works for this robot (SI units).
num_steps: 0
friction: 0.7
contact_stiffness: 3.0e5   # N/m per contact point
contact_damping: 3.0e3     # N s/m per contact point
solver_iterations: 10
# physics_rate_hz: unset, derived from scene.engine and simulation.plant.model (docs/simulation.md)
