# The libraries that run filters and what surrounds them, one folder each (OpenCV's module layout):
# CMakeLists.txt, include/icv/<lib>/ (the public contract) and src/. Each exports only its own
# include folder, so a library that includes another's header without linking it fails to compile.
# The order is the dependency order (docs/architecture.md).
add_subdirectory(icimage)
add_subdirectory(geometry)
add_subdirectory(localisation)
add_subdirectory(stereo)
add_subdirectory(world)
add_subdirectory(saliency)
add_subdirectory(autolearn)
add_subdirectory(pipeline)
