nlos_module(nlos_recon nlos_core TBB::tbb)
