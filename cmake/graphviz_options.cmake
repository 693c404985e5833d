# Options for `cmake --graphviz` (scripts/architecture-graph.sh copies this file into the build
# folder as CMakeGraphVizOptions.cmake): the library's own module targets only.
set(GRAPHVIZ_GRAPH_NAME "prtlight modules")
set(GRAPHVIZ_EXECUTABLES FALSE)
set(GRAPHVIZ_EXTERNAL_LIBS FALSE)
set(GRAPHVIZ_INTERFACE_LIBS FALSE)
set(GRAPHVIZ_GENERATE_PER_TARGET FALSE)
set(GRAPHVIZ_GENERATE_DEPENDERS FALSE)
set(GRAPHVIZ_IGNORE_TARGETS "prtlight_warnings;prtlight_internal;prtlight_testing;prtlight_glad;prtlight_runtime")
