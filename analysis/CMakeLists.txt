nlos_module(nlos_analysis nlos_core nlos_recon TBB::tbb)
