add_library(lpm_neighbors STATIC CellList.cpp KdTree.cpp NeighborSearch.cpp)
target_link_libraries(lpm_neighbors PUBLIC lpm_geometry PRIVATE nanoflann::nanoflann)
