uav1_start_m = ["a", 2]
