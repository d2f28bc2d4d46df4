# CMakeGraphVizOptions for docs/architecture.md (cmake/architecture.cmake copies it into the graph's
# build folder): the project's libraries and their direct links, nothing else.
set(GRAPHVIZ_GRAPH_NAME "icvision")
set(GRAPHVIZ_EXECUTABLES FALSE)
set(GRAPHVIZ_EXTERNAL_LIBS FALSE)
set(GRAPHVIZ_INTERFACE_LIBS FALSE)
set(GRAPHVIZ_GENERATE_PER_TARGET FALSE)
set(GRAPHVIZ_GENERATE_DEPENDERS FALSE)
