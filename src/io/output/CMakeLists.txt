add_library(lpm_output STATIC
  AtomicFile.cpp
  Checkpoint.cpp
  Json.cpp
  Snapshot.cpp
  Xdmf.cpp)
target_include_directories(lpm_output PUBLIC ${PROJECT_SOURCE_DIR}/src)
# HDF5 is public: readers (tests, the app's `info`) use the C API on the files written here.
target_link_libraries(lpm_output PUBLIC lpm_particles hdf5::hdf5 PRIVATE fmt::fmt ZLIB::ZLIB)
