add_library(smurf
  core/bounds.cpp
  core/curvature.cpp
  core/hit_list.cpp
  core/ray.cpp
  core/smurf.cpp
  core/vec.cpp
  core/atomic_write.cpp
  math/scalar_function.cpp
  analytic/implicit_smurf.cpp
  analytic/parametric_smurf.cpp
  analytic/library.cpp
  volume/scal_vol_data.cpp
  volume/readers.cpp
  volume/vect_vol_data.cpp
  stream/streamline.cpp
  stream/stream_surface.cpp
  stream/stream_smurf.cpp
  npr/curvature_lines.cpp
  npr/line_art.cpp
  npr/ink_raster.cpp
  npr/outlines.cpp
  npr/polyline.cpp
  iso/iso_smurf.cpp
  mesh/mesh_io.cpp
  mesh/poly_smurf.cpp
  mesh/mesh_topology.cpp
  mesh/mesh_geometry.cpp
  mesh/mesh_curvature.cpp
  mesh/reference_meshes.cpp
  scene/smurf_set.cpp
  scene/scene_file.cpp
  render/camera.cpp
  render/colormap.cpp
  render/image.cpp
  render/parallel.cpp
  render/renderer.cpp
)
add_library(smurf::smurf ALIAS smurf)
set_target_properties(smurf PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                       EXPORT_NAME smurf)
target_include_directories(smurf PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(smurf PUBLIC cxx_std_20)
find_package(ZLIB REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)
target_link_libraries(smurf PUBLIC glm::glm PRIVATE TBB::tbb PkgConfig::OIIO ZLIB::ZLIB nlohmann_json::nlohmann_json embree)
target_compile_options(smurf PRIVATE ${SMURF_WARNINGS})
