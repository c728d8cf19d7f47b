# The library in components, one per family (DESIGN.md's dependency order): a program links
# only what it uses. smurf::smurf is all of them.
find_package(ZLIB REQUIRED)
find_package(EXPAT REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(embree 3 CONFIG REQUIRED)

# smurf_component(name SOURCES ... PUBLIC deps... PRIVATE deps...)
function(smurf_component name)
  cmake_parse_arguments(C "" "" "SOURCES;PUBLIC;PRIVATE" ${ARGN})
  add_library(smurf_${name} ${C_SOURCES})
  add_library(smurf::${name} ALIAS smurf_${name})
  set_target_properties(smurf_${name} PROPERTIES VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
                                                 EXPORT_NAME ${name})
  target_include_directories(smurf_${name} PUBLIC
    $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
    $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  target_compile_features(smurf_${name} PUBLIC cxx_std_20)
  target_compile_options(smurf_${name} PRIVATE ${SMURF_WARNINGS})
  target_link_libraries(smurf_${name} PUBLIC ${C_PUBLIC} PRIVATE ${C_PRIVATE})
  if(BUILD_SHARED_LIBS AND CMAKE_SYSTEM_NAME STREQUAL "Linux")
    # Each component names every component it uses: a missing one fails here, not in a user's link.
    target_link_options(smurf_${name} PRIVATE "LINKER:--no-undefined")
  endif()
  set_property(GLOBAL APPEND PROPERTY SMURF_COMPONENTS smurf_${name})
endfunction()

# smurf_module(name OF component SOURCE files... DEFINE macro LIBS libs... [INCLUDES dirs...]
#              [SHARED_SOURCES files...]):
# code that brings a heavy library (OpenImageIO, OpenVDB, GDCM) is kept out of the component.
# In the shared build it is the module libsmurf_<name>.so next to the component's library,
# which opens it on first use (the macro names its file; detail::loadModuleBeside) and depends
# on it being built; in a static build the files are linked into the component. A module
# links smurf_core, not its component; SHARED_SOURCES are the component's own files that it
# needs a copy of.
function(smurf_module name)
  cmake_parse_arguments(M "" "OF;DEFINE" "SOURCE;LIBS;INCLUDES;SHARED_SOURCES" ${ARGN})
  if(BUILD_SHARED_LIBS)
    add_library(smurf_${name} MODULE ${M_SOURCE} ${M_SHARED_SOURCES})
    target_include_directories(smurf_${name} PRIVATE ${PROJECT_SOURCE_DIR}/include)
    target_include_directories(smurf_${name} SYSTEM PRIVATE ${M_INCLUDES})
    target_link_libraries(smurf_${name} PRIVATE ${M_LIBS})
    target_compile_features(smurf_${name} PRIVATE cxx_std_20)
    target_compile_options(smurf_${name} PRIVATE ${SMURF_WARNINGS})
    target_link_options(smurf_${name} PRIVATE "LINKER:--no-undefined")
    target_compile_definitions(smurf_${M_OF} PRIVATE ${M_DEFINE}="$<TARGET_FILE_NAME:smurf_${name}>")
    add_dependencies(smurf_${M_OF} smurf_${name})
    install(TARGETS smurf_${name} LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})
  else()
    target_sources(smurf_${M_OF} PRIVATE ${M_SOURCE})
    target_include_directories(smurf_${M_OF} SYSTEM PRIVATE ${M_INCLUDES})
    target_link_libraries(smurf_${M_OF} PRIVATE ${M_LIBS})
  endif()
endfunction()

# core: rays, hit lists, points, curvature, sets; math; analytic surfaces.
smurf_component(core
  SOURCES core/bounds.cpp core/curvature.cpp core/hit_list.cpp core/ray.cpp core/smurf.cpp
          core/smurf_set.cpp core/vec.cpp core/atomic_write.cpp core/large_arrays.cpp core/module_loader.cpp core/reader_util.cpp core/vtk_xml.cpp core/poly_data.cpp
          math/scalar_function.cpp math/implicit_polynomial.cpp
          analytic/implicit_smurf.cpp analytic/parametric_smurf.cpp analytic/library.cpp
  PUBLIC glm::glm PRIVATE ZLIB::ZLIB EXPAT::EXPAT ${CMAKE_DL_LIBS})
# volume: scalar and vector fields, their readers, iso-surfaces.
smurf_component(volume
  SOURCES volume/scal_vol_data.cpp volume/samples.cpp volume/readers.cpp volume/grid_util.cpp volume/nifti.cpp volume/metaimage.cpp volume/vtk_xml.cpp volume/dicom.cpp volume/child_process.cpp volume/vdb.cpp volume/vect_vol_data.cpp volume/vector_readers.cpp
          iso/iso_smurf.cpp
  PUBLIC smurf::core PRIVATE ZLIB::ZLIB TBB::tbb)
# DICOM series through GDCM (Debian libgdcm-dev), when it is installed: optional at build
# time (readDicomSeries says how to get it otherwise); the setup script installs it. GDCM
# builds its dictionaries when its libraries load (0.029 of the tool's 0.038 s start): the shared
# build keeps volume/dicom_gdcm.cpp in a module, loaded on the first DICOM series read.
find_package(GDCM CONFIG QUIET)
if(GDCM_FOUND AND TARGET gdcmMSFF)
  target_compile_definitions(smurf_volume PRIVATE SMURF_HAVE_GDCM)
  smurf_module(dicom OF volume SOURCE volume/dicom_gdcm.cpp SHARED_SOURCES volume/child_process.cpp DEFINE SMURF_DICOM_MODULE
               LIBS smurf_core gdcmMSFF)
  set(SMURF_HAVE_GDCM ON PARENT_SCOPE)
  message(STATUS "smurf: DICOM series through GDCM ${GDCM_VERSION}")
else()
  message(STATUS "smurf: GDCM not found; DICOM series cannot be read (Debian: libgdcm-dev)")
endif()
# OpenVDB grids (Debian libopenvdb-dev, which ships no CMake config; its headers need boost's
# and it links Imath), when installed: optional at build time (readVdb says how to get it
# otherwise); the setup script installs it. Only volume/vdb_openvdb.cpp includes its headers.
# Loading OpenVDB (68,866 symbol relocations) took half of the smurf tool's 0.09 s start: the
# shared build keeps that file in a module next to libsmurf_volume, loaded on the first .vdb
# file read or written; a static build links it in.
find_path(OPENVDB_INCLUDE_DIR openvdb/openvdb.h)
find_path(BOOST_CONVERSION_DIR boost/numeric/conversion/conversion_traits.hpp)
find_library(OPENVDB_LIBRARY openvdb)
find_library(IMATH_LIBRARY NAMES Imath-3_1 Imath)
if(OPENVDB_INCLUDE_DIR AND BOOST_CONVERSION_DIR AND OPENVDB_LIBRARY AND IMATH_LIBRARY)
  target_compile_definitions(smurf_volume PRIVATE SMURF_HAVE_OPENVDB)
  # The module links smurf_core alone (vdb_tree.h), so that libsmurf_volume can depend on it.
  smurf_module(vdb OF volume SOURCE volume/vdb_openvdb.cpp DEFINE SMURF_VDB_MODULE
               LIBS smurf_core ${OPENVDB_LIBRARY} ${IMATH_LIBRARY} TBB::tbb INCLUDES ${OPENVDB_INCLUDE_DIR})
  set(SMURF_HAVE_OPENVDB ON PARENT_SCOPE)
  message(STATUS "smurf: OpenVDB grids through ${OPENVDB_LIBRARY}")
else()
  message(STATUS "smurf: OpenVDB not found; .vdb grids cannot be read (Debian: libopenvdb-dev)")
endif()
# mesh: triangle meshes, Embree ray casting, mesh curvature.
smurf_component(mesh
  SOURCES mesh/mesh_io.cpp mesh/poly_smurf.cpp mesh/poly_batches.cpp mesh/mesh_topology.cpp mesh/vertex_faces.cpp
          mesh/mesh_geometry.cpp mesh/mesh_curvature.cpp mesh/height_fit.cpp mesh/curvature_output.cpp mesh/reference_meshes.cpp
  PUBLIC smurf::core PRIVATE embree TBB::tbb)
# stream: streamlines and stream surfaces (a pre-integrated stream surface is a mesh).
smurf_component(stream
  SOURCES stream/streamline.cpp stream/stream_surface.cpp stream/stream_smurf.cpp stream/flow_patches.cpp
  PUBLIC smurf::core smurf::volume smurf::mesh)
# render: cameras, images, parallel pixel loops, the renderer.
smurf_component(render
  SOURCES render/camera.cpp render/colormap.cpp render/image.cpp render/parallel.cpp render/png_writer.cpp
          render/renderer.cpp
  PUBLIC smurf::core PRIVATE TBB::tbb ZLIB::ZLIB)
# npr: curvature lines and line art (through any Smurf; the mesh path needs the mesh).
smurf_component(npr
  SOURCES npr/curvature_lines.cpp npr/line_art.cpp npr/visibility.cpp npr/hatching.cpp npr/tone.cpp
          npr/svg_writer.cpp npr/line_export.cpp npr/ink_raster.cpp npr/outlines.cpp npr/polyline.cpp
          npr/mesh_contours.cpp npr/even_tone.cpp npr/merge.cpp
  PUBLIC smurf::core smurf::mesh smurf::render PRIVATE TBB::tbb)
# scene: JSON scene files of every kind of surface.
smurf_component(scene
  SOURCES scene/scene_file.cpp
  PUBLIC smurf::core smurf::volume smurf::mesh smurf::stream smurf::render PRIVATE nlohmann_json::nlohmann_json)

# Image files go through OpenImageIO, which brings about 260 shared libraries; loading them
# took 0.5 s at the start of every program linked with smurf. The shared build keeps the codec
# in a module next to libsmurf_render, loaded on the first image read or written; a static
# build links it in.
smurf_module(oiio OF render SOURCE render/oiio_codec.cpp DEFINE SMURF_IMAGE_MODULE LIBS PkgConfig::OIIO glm::glm)

# smurf::smurf: everything.
add_library(smurf INTERFACE)
add_library(smurf::smurf ALIAS smurf)
set_target_properties(smurf PROPERTIES EXPORT_NAME smurf)
target_link_libraries(smurf INTERFACE smurf::core smurf::volume smurf::mesh smurf::stream smurf::render
                                      smurf::npr smurf::scene)
