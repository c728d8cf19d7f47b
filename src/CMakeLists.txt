add_library(smurf
  core/bounds.cpp
  core/curvature.cpp
  core/hit_list.cpp
  core/ray.cpp
  core/smurf.cpp
  core/smurf_set.cpp
  core/vec.cpp
  core/atomic_write.cpp
  core/large_arrays.cpp
  math/scalar_function.cpp
  analytic/implicit_smurf.cpp
  analytic/parametric_smurf.cpp
  analytic/library.cpp
  volume/scal_vol_data.cpp
  volume/readers.cpp
  volume/vect_vol_data.cpp
  volume/vector_readers.cpp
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
  mesh/vertex_faces.cpp
  mesh/mesh_geometry.cpp
  mesh/mesh_curvature.cpp
  mesh/reference_meshes.cpp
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
target_link_libraries(smurf PUBLIC glm::glm PRIVATE TBB::tbb ZLIB::ZLIB nlohmann_json::nlohmann_json embree)
# Image files go through OpenImageIO, which brings about 260 shared libraries; loading them
# took 0.5 s at the start of every program linked with smurf. The shared build keeps the codec
# in a module next to libsmurf, loaded on the first image read or written; a static build
# links it in.
if(BUILD_SHARED_LIBS)
  add_library(smurf_oiio MODULE render/oiio_codec.cpp)
  target_link_libraries(smurf_oiio PRIVATE PkgConfig::OIIO)
  target_compile_options(smurf_oiio PRIVATE ${SMURF_WARNINGS})
  target_compile_definitions(smurf PRIVATE SMURF_IMAGE_MODULE="$<TARGET_FILE_NAME:smurf_oiio>")
  target_link_libraries(smurf PRIVATE ${CMAKE_DL_LIBS})
  add_dependencies(smurf smurf_oiio)
  install(TARGETS smurf_oiio LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
else()
  target_sources(smurf PRIVATE render/oiio_codec.cpp)
  target_link_libraries(smurf PRIVATE PkgConfig::OIIO)
endif()
target_compile_options(smurf PRIVATE ${SMURF_WARNINGS})
