find_package(GTest REQUIRED)
include(GoogleTest)

# One executable per unit, mirroring src/. Tests are discovered individually so that ctest
# names the failing case.
function(smurf_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE smurf::smurf GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_compile_options(${name} PRIVATE ${SMURF_WARNINGS})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60
                       PROPERTIES ENVIRONMENT "SMURF_DATA_DIR=${SMURF_DATA_DIR}")
endfunction()

smurf_test(core_test core/core_test.cpp core/smurf_set_test.cpp core/api_test.cpp core/poly_data_test.cpp
           core/extreme_rays_test.cpp)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(ZLIB REQUIRED)
target_link_libraries(core_test PRIVATE nlohmann_json::nlohmann_json ZLIB::ZLIB)
target_compile_definitions(core_test PRIVATE SMURF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
smurf_test(math_test math/interval_test.cpp math/interval_polynomial_test.cpp math/jet_test.cpp)
smurf_test(implicit_test analytic/implicit_test.cpp)
smurf_test(parametric_test analytic/parametric_test.cpp)
smurf_test(render_test render/render_test.cpp)

# The command-line tool: a render that must produce a file, and errors that must be clear.
add_test(NAME tool_render_png
         COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:smurf_tool> -DOUT=${CMAKE_CURRENT_BINARY_DIR}/tool_out
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/tool_render_test.cmake)
if(BUILD_SHARED_LIBS)
  add_test(NAME tool_image_module_missing
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:smurf_tool> -DLIB=$<TARGET_SONAME_FILE:smurf_render>
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/module_missing
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/image_module_missing_test.cmake)
endif()
add_test(NAME tool_unknown_surface
         COMMAND $<TARGET_FILE:smurf_tool> render --surface klein-bottle --no-progress -o x.png)
set_tests_properties(tool_unknown_surface PROPERTIES
  PASS_REGULAR_EXPRESSION "unknown surface 'klein-bottle'; known surfaces: sphere")
add_test(NAME tool_bad_size
         COMMAND $<TARGET_FILE:smurf_tool> render --size 12by4 -o x.png)
set_tests_properties(tool_bad_size PROPERTIES PASS_REGULAR_EXPRESSION "--size: expected WIDTHxHEIGHT")
foreach(j -1 100000)
  add_test(NAME tool_bad_threads_${j} COMMAND $<TARGET_FILE:smurf_tool> render --surface torus -j ${j} -o x.png)
  set_tests_properties(tool_bad_threads_${j} PROPERTIES PASS_REGULAR_EXPRESSION "--threads: expected 0 \\(all cores\\) to 4096, got ${j}")
endforeach()
add_test(NAME tool_too_many_seeds COMMAND $<TARGET_FILE:smurf_tool> render --stream abc --seed 1,1,1:2,1,1 --seeds 100000000 -o x.png)
set_tests_properties(tool_too_many_seeds PROPERTIES PASS_REGULAR_EXPRESSION "--seeds: Value 100000000 not in range 2 to 100000")
add_test(NAME tool_too_many_strokes COMMAND $<TARGET_FILE:smurf_tool> lineart --surface torus --strokes 100000000 -o x.svg)
set_tests_properties(tool_too_many_strokes PROPERTIES PASS_REGULAR_EXPRESSION "--strokes: Value 100000000 not in range")
# Hostile inputs as a table (lying headers, bombs, truncation, bad numbers, options out of range),
# each under a memory limit: a clear error naming file and field, the right exit code, nothing
# left behind, memory bounded (not under the sanitizers, whose shadow memory needs more address
# space than any such limit allows). Any Python 3 runs it; Debian's is the one the build uses.
find_program(SMURF_PYTHON3 NAMES python3 HINTS /usr/bin)
add_test(NAME tool_hostile_inputs
         COMMAND ${SMURF_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/apps/tool_hostile_inputs_test.py $<TARGET_FILE:smurf_tool>
                 ${CMAKE_CURRENT_BINARY_DIR}/hostile_inputs)
# Volumes by extension: NIfTI (gzip), a MetaImage with a detached data file, a NIfTI pair,
# VTK XML image data; a stream surface of a VTK XML curvilinear grid.
foreach(f nifti1_int16_sform.nii.gz meta_short.mhd pair_uint8.img vti_appended_zlib_be.vti)
  add_test(NAME tool_volume_${f} COMMAND $<TARGET_FILE:smurf_tool> render --volume ${PROJECT_SOURCE_DIR}/data/formats/${f}
                                         --iso 150 --size 64x64 --no-progress -o ${CMAKE_CURRENT_BINARY_DIR}/volume_${f}.png)
endforeach()
add_test(NAME tool_stream_vts COMMAND $<TARGET_FILE:smurf_tool> render --stream ${PROJECT_SOURCE_DIR}/data/formats/vts_appended_zlib.vts
                                       --seed 1,0.5,1:1,2.5,1 --time 0.3 --size 64x64 --no-progress -o ${CMAKE_CURRENT_BINARY_DIR}/stream_vts.png)
# Exports ParaView and MeshLab open: a stream surface with curvature and s, t; a VTK XML
# mesh's curvature as PLY; line-art strokes as polylines.
add_test(NAME tool_export_stream COMMAND $<TARGET_FILE:smurf_tool> export --stream screw --seed 0.2,0,0:1.5,0,0 --time 2
                                         -o ${CMAKE_CURRENT_BINARY_DIR}/helicoid.vtp)
set_tests_properties(tool_export_stream PROPERTIES
  PASS_REGULAR_EXPRESSION "smurf export: [0-9]+ points, [0-9]+ triangles, arrays Normals k1 k2 mean gaussian d1 d2 defined boundary s t")
add_test(NAME tool_curvature_ply COMMAND $<TARGET_FILE:smurf_tool> curvature ${PROJECT_SOURCE_DIR}/data/formats/vtp_binary.vtp
                                         -o ${CMAKE_CURRENT_BINARY_DIR}/sphere_curvature.ply)
add_test(NAME tool_export_volume_refused COMMAND $<TARGET_FILE:smurf_tool> export --volume x.nrrd --iso 1 -o x.vtp)
set_tests_properties(tool_export_volume_refused PROPERTIES PASS_REGULAR_EXPRESSION "give one surface that has a mesh")
add_test(NAME tool_export_bad_extension COMMAND $<TARGET_FILE:smurf_tool> lineart --surface torus -o x.svg --export x.obj)
set_tests_properties(tool_export_bad_extension PROPERTIES PASS_REGULAR_EXPRESSION "--export: 'x.obj' is not a .vtp")
add_test(NAME tool_lineart_export COMMAND $<TARGET_FILE:smurf_tool> lineart --surface torus --strokes 200 --no-progress
                                          -o ${CMAKE_CURRENT_BINARY_DIR}/torus_art.svg --export ${CMAKE_CURRENT_BINARY_DIR}/torus_strokes.vtp)
add_test(NAME tool_help COMMAND $<TARGET_FILE:smurf_tool> render --help)
set_tests_properties(tool_help PROPERTIES PASS_REGULAR_EXPRESSION "contour: the SMURF paper")

# The installed package, shared and static, used from outside projects through
# find_package(smurf), all of it and the core component alone.
add_test(NAME package_find_package
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${PROJECT_BINARY_DIR} -DSMURF_SOURCE=${PROJECT_SOURCE_DIR}
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/package
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/package_check
                 -DPYTHON=$<$<BOOL:${SMURF_BUILD_PYTHON}>:${Python_EXECUTABLE}>
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/package/run_package_test.cmake)
set_tests_properties(package_find_package PROPERTIES TIMEOUT 1500 RUN_SERIAL TRUE)

# The examples run and write their pictures.
if(SMURF_BUILD_EXAMPLES)
  set(example_out ${CMAKE_CURRENT_BINARY_DIR}/example_out)
  file(MAKE_DIRECTORY ${example_out})
  add_test(NAME example_fig9_contours COMMAND fig9_contours ${example_out}/fig9_contours.png)
  add_test(NAME example_curvature_colors COMMAND curvature_colors ${example_out})
  add_test(NAME example_readme COMMAND readme_example)
  add_test(NAME example_api_tour COMMAND api_tour ${example_out})
  set_tests_properties(example_api_tour PROPERTIES PASS_REGULAR_EXPRESSION "all sections answered as expected")
  add_test(NAME doc_api_snippets
           COMMAND ${CMAKE_COMMAND} -DEXAMPLE=${PROJECT_SOURCE_DIR}/examples/api_tour.cpp
                   -DGUIDE=${PROJECT_SOURCE_DIR}/docs/api.md -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/doc_snippets_test.cmake)
  add_test(NAME example_fig10 COMMAND fig10_gaussian_curvature ${example_out}/fig10.png)
  add_test(NAME example_fig11 COMMAND fig11_curvature_lines ${example_out}/fig11.png)
  # The examples on the sample data that ships in data/ run everywhere.
  set(samples ${PROJECT_SOURCE_DIR}/data)
  add_test(NAME example_fig7_skull COMMAND fig7_curvature_crosses ${example_out}/fig7_skull.png
           ${samples}/volumes/skull_64.nii.gz 2.9)
  add_test(NAME example_transparent_brain COMMAND transparent_layers ${example_out}/transparent_brain.png
           ${samples}/volumes/colin27_brain.nii.gz 45 100)
  add_test(NAME example_fig9_heart COMMAND fig9_contours ${example_out}/fig9_heart.png ${samples}/volumes/heart.vti 100)
  add_test(NAME example_stream_surfaces COMMAND stream_surfaces ${example_out} ${samples})
  set_tests_properties(example_stream_surfaces PROPERTIES PASS_REGULAR_EXPRESSION "disk .* triangles")
  add_test(NAME tool_lineart
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:smurf_tool> -DDATA=${samples}
                   -DOUT=${CMAKE_CURRENT_BINARY_DIR}/tool_lineart_out -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/tool_lineart_test.cmake)
  # The scene files of docs/scenes/: those on data/ and the analytic ones everywhere, those on
  # ../shared/data with it.
  foreach(scene brain_layers analytic_mix stream_helicoid)
    add_test(NAME doc_scene_${scene} COMMAND smurf_tool render ${PROJECT_SOURCE_DIR}/docs/scenes/${scene}.json
             --no-progress -o ${example_out}/scene_${scene}.png)
  endforeach()
  # The examples on the paper's datasets skip when ../shared/data is absent (never in CI).
  set(with_data ${CMAKE_COMMAND} -DDATA=${SMURF_DATA_DIR} -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/with_data.cmake --)
  add_test(NAME example_fig7 COMMAND ${with_data} $<TARGET_FILE:fig7_curvature_crosses> ${example_out}/fig7.png
           ${SMURF_DATA_DIR}/volumes/cthead_256x256x113_uint16be.raw 1150 256x256x113:uint16:big:1,1,2)
  add_test(NAME example_transparent_layers COMMAND ${with_data} $<TARGET_FILE:transparent_layers>
           ${example_out}/transparent.png ${SMURF_DATA_DIR}/volumes/tooth_103x94x161_uint8.raw 120 215 103x94x161:uint8)
  add_test(NAME example_fig8_lobster COMMAND ${with_data} $<TARGET_FILE:fig9_contours> ${example_out}/fig8_lobster.png
           ${SMURF_DATA_DIR}/volumes/lobster_301x324x56_uint8.raw 50 301x324x56:uint8:little:1,1,1.4)
  add_test(NAME example_stream_surfaces_shared COMMAND ${with_data} $<TARGET_FILE:stream_surfaces> ${example_out}
           ${SMURF_DATA_DIR})
  foreach(scene lobster tooth_layers)
    add_test(NAME doc_scene_${scene} COMMAND ${with_data} $<TARGET_FILE:smurf_tool> render
             ${PROJECT_SOURCE_DIR}/docs/scenes/${scene}.json --no-progress -o ${example_out}/scene_${scene}.png)
  endforeach()
  set_tests_properties(example_fig7 example_transparent_layers example_fig8_lobster example_stream_surfaces_shared
                       doc_scene_lobster doc_scene_tooth_layers PROPERTIES SKIP_REGULAR_EXPRESSION "SMURF-SKIP")
  set_tests_properties(example_stream_surfaces_shared PROPERTIES PASS_REGULAR_EXPRESSION "carotid .* triangles")
  set_tests_properties(example_readme PROPERTIES PASS_REGULAR_EXPRESSION "t=2.01274145509857")
endif()

smurf_test(volume_test volume/scal_vol_data_test.cpp volume/readers_test.cpp volume/oriented_grid_test.cpp
           volume/formats_test.cpp volume/vtk_xml_test.cpp volume/dicom_test.cpp volume/child_process_test.cpp
           volume/sample_data_test.cpp volume/stored_samples_test.cpp)
find_package(ZLIB REQUIRED)
target_link_libraries(volume_test PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json)
target_include_directories(volume_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(volume_test PRIVATE SMURF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
smurf_test(iso_test iso/iso_smurf_test.cpp iso/scale_space_test.cpp)
# --frame picks a volume of a NIfTI series, --grid a grid of an OpenVDB file; each is refused
# for the other formats.
add_test(NAME tool_frame_beyond_the_series
         COMMAND smurf_tool render --volume ${PROJECT_SOURCE_DIR}/data/formats/nifti1_int16_sform.nii.gz --iso 0 --frame 1 -o x.png)
set_tests_properties(tool_frame_beyond_the_series PROPERTIES
  PASS_REGULAR_EXPRESSION "dim\\[4\\]: volume 1 asked for, but the series has 1 \\(from 0\\)")
add_test(NAME tool_grid_of_a_nifti
         COMMAND smurf_tool render --volume ${PROJECT_SOURCE_DIR}/data/formats/nifti1_int16_sform.nii.gz --iso 0 --grid d -o x.png)
set_tests_properties(tool_grid_of_a_nifti PROPERTIES PASS_REGULAR_EXPRESSION "grid: names a grid of an OpenVDB \\(.vdb\\) file")
# OpenVDB grids: the test writes its files with OpenVDB itself, when smurf was built with it.
if(SMURF_HAVE_OPENVDB AND BUILD_SHARED_LIBS)
  add_test(NAME tool_vdb_module_missing
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:smurf_tool> -DLIB=$<TARGET_SONAME_FILE:smurf_volume>
                   -DDATA=${PROJECT_SOURCE_DIR}/data -DOUT=${CMAKE_CURRENT_BINARY_DIR}/vdb_module_missing
                   -DHEAVY=libopenvdb -DMODULE=libsmurf_vdb.so "-DWHAT=the OpenVDB module"
                   -DINPUT=${PROJECT_SOURCE_DIR}/data/formats/vdb_sphere_levelset.vdb -DNAME=vdb_sphere_levelset.vdb -DISO=0
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/module_missing_test.cmake)
endif()
# DICOM series: GDCM loads with the first series read.
if(SMURF_HAVE_GDCM AND BUILD_SHARED_LIBS)
  add_test(NAME tool_dicom_module_missing
           COMMAND ${CMAKE_COMMAND} -DTOOL=$<TARGET_FILE:smurf_tool> -DLIB=$<TARGET_SONAME_FILE:smurf_volume>
                   -DDATA=${PROJECT_SOURCE_DIR}/data -DOUT=${CMAKE_CURRENT_BINARY_DIR}/dicom_module_missing
                   -DHEAVY=libgdcm -DMODULE=libsmurf_dicom.so "-DWHAT=the DICOM module"
                   -DINPUT=${PROJECT_SOURCE_DIR}/data/formats/dicom_ct -DNAME=dicom_ct -DISO=-600
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/apps/module_missing_test.cmake)
endif()
if(SMURF_HAVE_OPENVDB)
  add_test(NAME tool_render_vdb_level_set
           COMMAND smurf_tool render --volume ${PROJECT_SOURCE_DIR}/data/formats/vdb_sphere_levelset.vdb --iso 0
                   --kernel catmull-rom --mode curvature --size 96x96 --no-progress -o ${CMAKE_CURRENT_BINARY_DIR}/tool_vdb.png)
  add_test(NAME tool_vdb_grid_not_found
           COMMAND smurf_tool render --volume ${PROJECT_SOURCE_DIR}/data/formats/vdb_sheared.vdb --grid pressure --iso 0 -o x.png)
  set_tests_properties(tool_vdb_grid_not_found PROPERTIES
    PASS_REGULAR_EXPRESSION "vdb_sheared.vdb': grid 'pressure': not in the file, which holds 'field' \\(float\\)")
endif()
smurf_test(vdb_test volume/vdb_test.cpp)
target_link_libraries(vdb_test PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json)
target_compile_definitions(vdb_test PRIVATE SMURF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(SMURF_HAVE_OPENVDB)
  target_compile_definitions(vdb_test PRIVATE SMURF_HAVE_OPENVDB)
  target_include_directories(vdb_test SYSTEM PRIVATE ${OPENVDB_INCLUDE_DIR})
  target_link_libraries(vdb_test PRIVATE ${OPENVDB_LIBRARY} ${IMATH_LIBRARY} TBB::tbb)
endif()
smurf_test(scene_test scene/scene_file_test.cpp)
target_compile_definitions(scene_test PRIVATE SMURF_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_test(NAME tool_render_scene
         COMMAND smurf_tool render ${CMAKE_CURRENT_SOURCE_DIR}/scene/scenes/small.json --no-progress
                 -o ${CMAKE_CURRENT_BINARY_DIR}/tool_scene.png)
add_test(NAME tool_scene_is_a_directory COMMAND smurf_tool render ${CMAKE_CURRENT_SOURCE_DIR}/scene/scenes -o x.png)
set_tests_properties(tool_scene_is_a_directory PROPERTIES PASS_REGULAR_EXPRESSION "scenes': a directory, not a scene file")
add_test(NAME tool_scene_and_surface_conflict
         COMMAND smurf_tool render ${CMAKE_CURRENT_SOURCE_DIR}/scene/scenes/small.json --surface torus -o x.png)
set_tests_properties(tool_scene_and_surface_conflict PROPERTIES PASS_REGULAR_EXPRESSION "either a scene file")
smurf_test(mesh_test mesh/mesh_test.cpp)
smurf_test(mesh_curvature_test mesh/mesh_curvature_test.cpp)
# The OpenMesh adapter is header-only: only its test (and a user's program) links OpenMesh.
find_package(OpenMesh CONFIG REQUIRED)
smurf_test(openmesh_adapter_test mesh/openmesh_adapter_test.cpp)
target_link_libraries(openmesh_adapter_test PRIVATE OpenMeshCore)
target_include_directories(mesh_curvature_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
smurf_test(curvature_tool_test apps/curvature_tool_test.cpp)
target_compile_definitions(curvature_tool_test PRIVATE SMURF_TOOL="$<TARGET_FILE:smurf_tool>")
add_dependencies(curvature_tool_test smurf_tool)
smurf_test(stream_test stream/streamline_test.cpp stream/stream_surface_test.cpp stream/curvilinear_test.cpp
           stream/flow_patches_test.cpp)
smurf_test(npr_test npr/curvature_lines_test.cpp npr/line_art_test.cpp npr/polyline_test.cpp npr/contours_test.cpp
          npr/even_tone_test.cpp)
target_include_directories(npr_test PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(npr_test PRIVATE TBB::tbb)  # core/parallel_chunks.h's loops (Parallel.*)

# The Python module: its pytest suite, one ctest test per file, with Debian's interpreter.
if(SMURF_BUILD_PYTHON)
  execute_process(COMMAND ${Python_EXECUTABLE} -c "import pytest" RESULT_VARIABLE smurf_pytest_rc
                  OUTPUT_QUIET ERROR_QUIET)
  if(smurf_pytest_rc EQUAL 0)
    add_executable(python_reference_hits python/reference_hits.cpp)
    target_link_libraries(python_reference_hits PRIVATE smurf::smurf)
    foreach(file test_families test_cpp_agreement test_arrays_and_errors test_pickle_threads_drawing)
      add_test(NAME python_${file}
               COMMAND ${Python_EXECUTABLE} -m pytest -q -p no:cacheprovider -r s
                       ${CMAKE_CURRENT_SOURCE_DIR}/python/${file}.py)
      set_tests_properties(python_${file} PROPERTIES ENVIRONMENT
        "PYTHONPATH=${PROJECT_BINARY_DIR}/python;SMURF_DATA_DIR=${SMURF_DATA_DIR};SMURF_REFERENCE_HITS=$<TARGET_FILE:python_reference_hits>")
    endforeach()
  else()
    message(WARNING "pytest is missing for ${Python_EXECUTABLE} (Debian: python3-pytest): "
                    "the Python module's tests are not run")
  endif()
  # The Python examples run (each asserts its own closed forms and exits non-zero otherwise).
  if(SMURF_BUILD_EXAMPLES)
    set(py_out ${CMAKE_CURRENT_BINARY_DIR}/python_examples)
    file(MAKE_DIRECTORY ${py_out})
    # smurf_python_example(name [NEEDS python-package] [ARGS arguments...])
    function(smurf_python_example name)
      cmake_parse_arguments(PARSE_ARGV 1 ex "" "NEEDS" "ARGS")
      if(ex_NEEDS)
        execute_process(COMMAND ${Python_EXECUTABLE} -c "import ${ex_NEEDS}" RESULT_VARIABLE rc OUTPUT_QUIET ERROR_QUIET)
        if(NOT rc EQUAL 0)
          message(WARNING "examples/python/${name}.py needs the Python package ${ex_NEEDS} "
                          "(Debian: python3-${ex_NEEDS}; scripts/setup-debian.sh installs it): not run")
          return()
        endif()
      endif()
      add_test(NAME example_python_${name} COMMAND ${Python_EXECUTABLE} ${PROJECT_SOURCE_DIR}/examples/python/${name}.py
               ${ex_ARGS} WORKING_DIRECTORY ${py_out})
      set_tests_properties(example_python_${name} PROPERTIES ENVIRONMENT "PYTHONPATH=${PROJECT_BINARY_DIR}/python")
    endfunction()
    smurf_python_example(stacked_iso_hits)
    smurf_python_example(line_art ARGS -o ${py_out}/lineart)
    smurf_python_example(mesh_curvature_plot NEEDS matplotlib ARGS -o ${py_out}/curvature.png)
    smurf_python_example(dask_frames NEEDS distributed ARGS -o ${py_out}/frames --frames 8 --size 160x120)
  endif()
endif()

# The libFuzzer target of scene files (scripts/fuzz.sh scene), only in a Clang build with
# SMURF_FUZZ on, whose flags instrument the whole library for the fuzzer.
option(SMURF_FUZZ "Build the libFuzzer target of scene files (Clang; scripts/fuzz.sh)" OFF)
if(SMURF_FUZZ)
  add_executable(scene_fuzz fuzz/scene_fuzz.cpp)
  target_link_libraries(scene_fuzz PRIVATE smurf::scene nlohmann_json::nlohmann_json)
  target_link_options(scene_fuzz PRIVATE -fsanitize=fuzzer)
endif()
