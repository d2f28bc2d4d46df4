# The project's own data generators, libraries behind tools in tools/:
# icv_demo (icv-make-demo: the demo data set, a green tea box on a table, with exact masks) and
# icv_sim (icv-sim: the stereo simulator).
add_subdirectory(demo)
add_subdirectory(sim)
