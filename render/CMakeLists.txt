nlos_module(nlos_render nlos_core embree TinyGLTF::TinyGLTF TBB::tbb)
