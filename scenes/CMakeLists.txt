nlos_module(nlos_scenes nlos_core)
