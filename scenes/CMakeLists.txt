# The scene generators depend on core only; TinyGLTF is linked so that the test_scenes_* tests can
# read the written files back with the same parser the renderer uses.
nlos_module(nlos_scenes nlos_core TinyGLTF::TinyGLTF)
