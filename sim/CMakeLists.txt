# sim: MuJoCo scenes, Embree LiDAR, OSMesa camera rig, IMU model. Emits estimator structs.
omnilivo_glob_library(omnilivo_sim sim omnilivo_estimator omnilivo_io omnilivo_rosbag omnilivo_sim_deps)
