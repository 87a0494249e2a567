# sim: MuJoCo scenes, Embree LiDAR, OSMesa camera rig, IMU model. Emits estimator structs.
omnilivo_library(omnilivo_sim
                 DIRS sim/motion sim/world sim/sensors sim/scenario sim/faults sim/sequence
                 DEPS omnilivo_pipeline omnilivo_io omnilivo_rosbag omnilivo_sim_deps)
