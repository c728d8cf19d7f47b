// The surface, volume and flow classes of the Python module. Names follow Python (snake_case);
// every surface lives in a std::shared_ptr that Python and the surface's points share.

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <limits>
#include <optional>
#include <type_traits>

#include "bindings.h"

namespace smurf::python {

namespace {

using SmurfClass = py::class_<Smurf, std::shared_ptr<Smurf>>;

constexpr double kInf = std::numeric_limits<double>::infinity();

// A read-only NumPy view of `count` rows of `columns` doubles owned by `owner` (no copy).
template <class T>
py::array view(const T* data, std::size_t count, std::size_t columns, py::handle owner) {
  std::vector<py::ssize_t> shape{py::ssize_t(count)};
  if (columns > 1) shape.push_back(py::ssize_t(columns));
  py::array a(py::dtype::of<double>(), shape, reinterpret_cast<const double*>(data), owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

// A volume's grid, or ValueError for analytic data (which has none).
const Grid& gridOf(const ScalVolData& v) {
  const SampledScalVolData* s = v.asSampled();
  if (!s) throw py::value_error(v.asSparse() ? "a sparse (OpenVDB) volume has no dense grid" : "an analytic volume has no grid");
  return s->grid();
}

// PolySmurf's options from the Python keywords (bvh: "low" or "medium").
PolyOptions polyOptions(bool robust, const std::string& bvh) {
  PolyOptions po;
  po.robust = robust;
  if (bvh == "low") po.bvhQuality = BvhQuality::Low;
  else if (bvh != "medium") throw py::value_error("bvh: '" + bvh + "' is not low or medium");
  return po;
}

void bindSmurf(py::module_& m) {
  SmurfClass(m, "Smurf", py::dynamic_attr(), R"doc(
A surface: every hit of a ray (sorted), the normal and the principal curvatures there.

The families are AnaSmurf (analytic implicit and parametric), IsoSmurf (iso-surfaces of
volumes), PolySmurf (triangle meshes), StreamSmurf (stream surfaces of flows) and SmurfSet
(several surfaces as one). Normals point outward; curvature is positive where the surface
bends away from its normal.)doc")
      .def("__repr__", [](const Smurf& s) { return "<smurf." + s.describe() + ">"; })
      .def("describe", &Smurf::describe, "What the surface is, in words.")
      .def_property_readonly("bounds", [](const Smurf& s) { return boundsArray(s.bounds()); },
                             "(2, 3) array: the lower and upper corner of the bounding box.")
      .def("_first_hits", &firstHits, py::arg("origins"), py::arg("directions"),
           py::arg("quantities") = py::make_tuple("position", "normal"), py::arg("t_min") = 0.0,
           py::arg("t_max") = kInf, "The arrays of Smurf.first_hits, as a dict.")
      .def("_hit_lists", &hitLists, py::arg("origins"), py::arg("directions"), py::arg("quantities") = py::tuple(),
           py::arg("t_min") = 0.0, py::arg("t_max") = kInf,
           "The arrays of Smurf.hit_lists, as a dict.");
}

void bindAnalytic(py::module_& m) {
  py::class_<AnaSmurf, Smurf, std::shared_ptr<AnaSmurf>>(m, "AnaSmurf", py::dynamic_attr(), R"doc(
Analytic surfaces: implicit f(x) = 0 (hits with guaranteed roots by interval arithmetic,
normals and curvature from exact derivatives) and parametric x(u, v).)doc")
      .def_static("sphere", [](py::handle c, double r) { return AnaSmurf::sphere(vec3(c, "center"), r); },
                  py::arg("center"), py::arg("radius"), "The implicit sphere |x - center| = radius.")
      .def_static("torus", &AnaSmurf::torus, py::arg("R"), py::arg("r"),
                  "The implicit torus about the z axis: tube radius r at distance R from the axis.")
      .def_static("ellipsoid", &AnaSmurf::ellipsoid, py::arg("a"), py::arg("b"), py::arg("c"),
                  "The implicit ellipsoid (x/a)^2 + (y/b)^2 + (z/c)^2 = 1.")
      .def_static("builtin", &AnaSmurf::builtin, py::arg("name"),
                  "A built-in surface by name (see builtin_names()).")
      .def_static("builtin_names", &AnaSmurf::builtinNames, "The names builtin() knows.")
      .def_property_readonly("name", &AnaSmurf::name, "The surface's name.")
      .def_property_readonly("kind", [](const AnaSmurf& s) {
        return s.kind() == AnaSmurf::Kind::Implicit ? "implicit" : "parametric";
      }, "\"implicit\" or \"parametric\".");
}

void bindMesh(py::module_& m) {
  py::class_<PolySmurf, Smurf, std::shared_ptr<PolySmurf>>(m, "PolySmurf", py::dynamic_attr(), R"doc(
A triangle mesh (Embree ray casting, hits refined in double precision, Phong normals,
per-vertex curvature interpolated on the faces).

PolySmurf(vertices, faces, name="mesh", robust=True, bvh="medium"): vertices (V, 3) float64, faces (F, 3)
integer indices into them. Both are copied (the mesh keeps its own arrays, and Embree its own
single-precision copy of the vertices). Meshes are checked as files are: a bad index or a
non-finite coordinate is a smurf.InvalidArgument. robust=False runs Embree's faster default
traversal, which can lose crossings at edges and vertices of an open mesh (PolyOptions::robust).
bvh="low" builds Embree's BVH with its Morton builder: faster to build, somewhat slower rays
(PolyOptions::bvhQuality; "medium", the default, is its SAH builder).)doc")
      .def(py::init([](py::handle vertices, py::handle faces, const std::string& name, bool robust, const std::string& bvh) {
             const std::vector<Vec3> v = rows3(vertices, "vertices");
             py::array fa = py::array::ensure(faces);
             if (!fa || (fa.dtype().kind() != 'i' && fa.dtype().kind() != 'u')) {
               throw py::type_error("faces: expected an (F, 3) array of integers");
             }
             auto f = py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>::ensure(fa);
             if (f.ndim() != 2 || f.shape(1) != 3) throw py::value_error("faces: expected an (F, 3) array");
             TriangleMesh mesh;
             mesh.positions = v;
             mesh.triangles.resize(std::size_t(f.shape(0)));
             const std::int64_t* p = f.data();
             for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
               for (int a = 0; a < 3; ++a) {
                 const std::int64_t k = p[3 * i + a];
                 if (k < 0 || k >= std::int64_t(v.size())) {
                   throw py::value_error("faces[" + std::to_string(i) + "]: vertex index " + std::to_string(k) +
                                         " out of range (" + std::to_string(v.size()) + " vertices)");
                 }
                 mesh.triangles[i][a] = std::uint32_t(k);
               }
             }
             return PolySmurf::fromMesh(std::move(mesh), name, polyOptions(robust, bvh));
           }),
           py::arg("vertices"), py::arg("faces"), py::arg("name") = "mesh", py::kw_only(), py::arg("robust") = true,
           py::arg("bvh") = "medium")
      .def_static("load", [](const std::filesystem::path& path, bool robust, const std::string& bvh) {
                    return PolySmurf::load(path, polyOptions(robust, bvh));
                  }, py::arg("path"), py::kw_only(), py::arg("robust") = true, py::arg("bvh") = "medium",
                  "Reads a mesh file: PLY (ASCII and binary), OFF, OBJ, STL, VTP; robust and bvh as for the constructor.")
      .def_property_readonly("robust", [](const PolySmurf& s) { return s.options().robust; },
                             "Whether Embree's robust traversal runs (see the constructor).")
      .def_property_readonly("bvh", [](const PolySmurf& s) {
        return std::string(s.options().bvhQuality == BvhQuality::Low ? "low" : "medium");
      }, "Embree's BVH builder, \"low\" or \"medium\" (see the constructor).")
      .def_property_readonly("name", &PolySmurf::name, "The mesh's name (its file name when loaded).")
      .def_property_readonly("vertices", [](py::object self) {
        const auto& m = self.cast<const PolySmurf&>().mesh();
        return view(m.positions.data(), m.positions.size(), 3, self);
      }, "(V, 3) float64, read-only view of the mesh's vertices (as validated and oriented).")
      .def_property_readonly("faces", [](const PolySmurf& s) {
        const auto& t = s.mesh().triangles;
        py::array_t<std::int64_t> a({py::ssize_t(t.size()), py::ssize_t(3)});
        for (std::size_t i = 0; i < t.size(); ++i) {
          for (int k = 0; k < 3; ++k) a.mutable_data()[3 * i + k] = t[i][k];
        }
        return a;
      }, "(F, 3) int64: the triangles (a copy).")
      .def("_vertex_curvature", &vertexCurvature, py::arg("method") = "jet");
}

namespace {

// The samples of a Volume(samples, ...) as the volume stores them: a 3-D array of float32,
// (u)int8 or (u)int16 in its own type, any other converted to float32; `size` its (x, y, z)
// extent.
SampleVector volumeSamples(py::handle samples, std::array<int, 3>& size) {
  auto shaped = [&](const py::array& a) {
    if (a.ndim() != 3) throw py::value_error("samples: expected a 3-D array indexed [z, y, x]");
    size = {int(a.shape(2)), int(a.shape(1)), int(a.shape(0))};
  };
  std::optional<SampleVector> kept;
  auto keep = [&](auto type) {
    using T = typename decltype(type)::type;
    if (kept || !py::isinstance<py::array_t<T>>(samples)) return;
    const auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(samples);
    shaped(a);
    kept = SampleVector(std::vector<T>(a.data(), a.data() + a.size()));
  };
  keep(std::type_identity<float>{});
  keep(std::type_identity<std::uint8_t>{});
  keep(std::type_identity<std::int8_t>{});
  keep(std::type_identity<std::uint16_t>{});
  keep(std::type_identity<std::int16_t>{});
  if (kept) return std::move(*kept);
  const auto a = float64Array(samples, "samples");
  shaped(a);
  std::vector<float> v(std::size_t(a.size()));
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = float(a.data()[i]);
  return v;
}

// The numpy type of stored samples.
py::dtype dtypeOf(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8: return py::dtype::of<std::uint8_t>();
    case VoxelType::Int8: return py::dtype::of<std::int8_t>();
    case VoxelType::UInt16: return py::dtype::of<std::uint16_t>();
    case VoxelType::Int16: return py::dtype::of<std::int16_t>();
    default: return py::dtype::of<float>();
  }
}

}  // namespace

void bindVolumes(py::module_& m) {
  py::class_<ScalVolData, std::shared_ptr<ScalVolData>>(m, "Volume", py::dynamic_attr(), R"doc(
A scalar field on a volume: samples on a regular grid (read from a file or given as an
array), reconstructed by the kernel the iso-surface asks for.

Volume(samples, spacing=(1, 1, 1), origin=(0, 0, 0), direction=None, name="array"): samples
is a 3-D array indexed samples[z, y, x] (C order, so x varies fastest in memory, as the
library's grids); it is copied, as it is for float32, uint8, int8, uint16 and int16 arrays
(a CT scan of uint8 keeps a quarter of float's memory) and into float32 otherwise. spacing and
origin are (x, y, z). direction, for an oriented grid, is a (3, 3) array whose column a is the
world direction of index axis a (0: x, the last index of samples; 1: y; 2: z); sample
[k, j, i] then sits at origin + direction @ ((i, j, k) * spacing). None: axis-aligned.)doc")
      .def(py::init([](py::handle samples, py::handle spacing, py::handle origin, py::handle direction,
                       const std::string& name) {
             Grid g;
             SampleVector values = volumeSamples(samples, g.size);
             g.spacing = vec3(spacing, "spacing");
             g.origin = vec3(origin, "origin");
             if (!direction.is_none()) {
               const auto m = float64Array(direction, "direction");
               if (m.ndim() != 2 || m.shape(0) != 3 || m.shape(1) != 3) {
                 throw py::value_error("direction: expected a (3, 3) array");
               }
               for (int r = 0; r < 3; ++r) {
                 for (int c = 0; c < 3; ++c) g.direction[c][r] = m.data()[3 * r + c];  // column c: axis c
               }
             }
             return std::shared_ptr<ScalVolData>(std::make_shared<SampledScalVolData>(g, std::move(values), name));
           }),
           py::arg("samples"), py::arg("spacing") = py::make_tuple(1.0, 1.0, 1.0),
           py::arg("origin") = py::make_tuple(0.0, 0.0, 0.0), py::arg("direction") = py::none(),
           py::arg("name") = "array")
      .def("__repr__", [](const ScalVolData& v) { return "<smurf.Volume '" + v.name() + "'>"; })
      .def_property_readonly("name", &ScalVolData::name, "The volume's name (its file name when read).")
      .def_property_readonly("sparse", [](const ScalVolData& v) { return v.asSparse() != nullptr; },
                             "True for an OpenVDB grid, kept as its tree (no shape, samples or grid arrays).")
      .def_property_readonly("level_set", [](const ScalVolData& v) { return v.asSparse() && v.asSparse()->levelSet(); },
                             "True for an OpenVDB grid of class level set (its iso-surfaces default to orientation \"level-set\").")
      .def_property_readonly("bounds", [](const ScalVolData& v) { return boundsArray(v.bounds()); },
                             "(2, 3) array: the first and the last grid point's world position.")
      .def_property_readonly("shape", [](const ScalVolData& v) {
        const Grid& g = gridOf(v);
        return py::make_tuple(g.size[2], g.size[1], g.size[0]);
      }, "(nz, ny, nx): the grid's size in the order samples are indexed.")
      .def_property_readonly("spacing", [](const ScalVolData& v) {
        const Grid& g = gridOf(v);
        return py::make_tuple(g.spacing.x, g.spacing.y, g.spacing.z);
      }, "(sx, sy, sz): the world distance between neighbouring samples along x, y, z.")
      .def_property_readonly("direction", [](const ScalVolData& v) {
        const Grid& g = gridOf(v);
        py::array_t<double> m({py::ssize_t(3), py::ssize_t(3)});
        for (int r = 0; r < 3; ++r) {
          for (int c = 0; c < 3; ++c) m.mutable_data()[3 * r + c] = g.direction[c][r];
        }
        return m;
      }, "(3, 3): column a is the world direction of index axis a (x, y, z); the identity when axis-aligned.")
      .def_property_readonly("origin", [](const ScalVolData& v) {
        const Grid& g = gridOf(v);
        return py::make_tuple(g.origin.x, g.origin.y, g.origin.z);
      }, "(x, y, z): the world position of samples[0, 0, 0].")
      .def_property_readonly("samples", [](py::object self) {
        const SampledScalVolData* s = self.cast<const ScalVolData&>().asSampled();
        if (!s) throw py::value_error("an analytic volume has no samples");
        const Grid& g = s->grid();
        py::array a(dtypeOf(s->samples().type()), {g.size[2], g.size[1], g.size[0]}, s->samples().data(), self);
        py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
        return a;
      }, "[z, y, x] in the type the volume stores (float32, uint8, int8, uint16 or int16), a read-only view (no copy).")
      .def("values", [](const ScalVolData& v, py::handle points, const std::string& kernel) {
        const std::vector<Vec3> x = rows3(points, "points");
        const Kernel k = parseKernel(kernel);
        py::array_t<double> out(py::ssize_t(x.size()));
        double* p = out.mutable_data();
        {
          py::gil_scoped_release release;
          VoxelCache cache;
          for (std::size_t i = 0; i < x.size(); ++i) p[i] = v.value(x[i], k, cache);
        }
        return out;
      }, py::arg("points"), py::arg("kernel") = "trilinear",
      "The field at (N, 3) world points, reconstructed with `kernel`.");

  m.def("vdb_supported", &vdbSupported, "True when smurf was built with OpenVDB (.vdb volumes read and write).");
  m.def("write_volume", [](const ScalVolData& volume, const std::filesystem::path& path) {
    const auto* sampled = volume.asSampled();
    if (!sampled) throw InvalidArgument("write_volume: '" + volume.name() + "' is analytic; only sampled volumes are written");
    writeVolume(*sampled, path);
  }, py::arg("volume"), py::arg("path"), R"doc(
Writes a sampled volume by extension: .nrrd, .nii / .nii.gz, .mha (zlib), .vti (VTK XML, zlib),
.vdb (OpenVDB, sparse: samples equal to the one at index (0, 0, 0) are left out as the
background), with its grid's index-to-world map.)doc");

  m.def("export_surface", [](const Smurf& surface, const std::filesystem::path& path) {
    PolyData data;
    {
      py::gil_scoped_release release;
      data = surfacePolyData(surface);
    }
    writePolyData(data, path);
  }, py::arg("surface"), py::arg("path"), R"doc(
Writes a mesh (PolySmurf) or a stream surface (StreamSmurf) with its per-vertex curvature as VTK
XML PolyData (.vtp, ParaView) or PLY (.ply, MeshLab): the arrays Normals, k1, k2, mean,
gaussian, d1, d2, defined, boundary, and a stream surface's s and t.)doc");

  m.def("read_volume", [](const std::filesystem::path& path, const std::string& raw, const std::string& grid, int frame) {
    if (!raw.empty() && (!grid.empty() || frame >= 0)) throw InvalidArgument("read_volume: grid and frame do not apply to a raw volume");
    if (!raw.empty()) return std::shared_ptr<ScalVolData>(readRaw(path, parseRawFormat(raw)));
    return readScalarField(path, VolumeSelection{grid, frame});
  }, py::arg("path"), py::arg("raw") = "", py::arg("grid") = "", py::arg("frame") = -1, R"doc(
Reads a volume by extension: NRRD (.nrrd, .nhdr; raw and gzip), NIfTI-1/2 (.nii, .nii.gz, a
.hdr/.img pair), MetaImage (.mha, .mhd), VTK legacy (.vtk), VTK XML image data (.vti), a
DICOM series (a folder) or an OpenVDB grid (.vdb, kept sparse: grid="name" picks one of a file
of several; frame=k picks volume k of a NIfTI time series); or a headerless raw file with raw="NXxNYxNZ:type[:endian[:sx,sy,sz]]", for example
raw="301x324x56:uint8:little:1,1,1.4".)doc");

  py::class_<IsoSmurf, Smurf, std::shared_ptr<IsoSmurf>>(m, "IsoSmurf", py::dynamic_attr(), R"doc(
The iso-surface f(x) = iso_value of a volume, ray cast without meshing: exact crossings of the
reconstructed field, normals and curvature from the kernel's derivatives.

IsoSmurf(volume, iso_value, kernel="trilinear", orientation=None):
kernel: "trilinear", "catmull-rom", "bspline" (approximating, smooths), "bspline-interp" (not
for a sparse .vdb volume);
orientation: "density" (inside where f is above the iso-value: CT, densities) or
"level-set" (inside where f is below it: signed distance fields, level sets); None: level-set
for an OpenVDB level set, else density.)doc")
      .def(py::init([](std::shared_ptr<ScalVolData> volume, double iso, const std::string& kernel,
                       const std::optional<std::string>& orientation) {
             if (!volume) throw InvalidArgument("IsoSmurf: no volume given");
             IsoOptions o;
             o.kernel = parseKernel(kernel);
             o.orientation = orientation ? parseIsoOrientation(*orientation) : naturalOrientation(*volume);
             return IsoSmurf::create(std::move(volume), iso, o);
           }),
           py::arg("volume"), py::arg("iso_value"), py::arg("kernel") = "trilinear", py::arg("orientation") = py::none())
      .def_property_readonly("iso_value", &IsoSmurf::isoValue, "The iso-value.")
      .def_property_readonly("kernel", [](const IsoSmurf& s) { return std::string(kernelName(s.options().kernel)); },
                             "The reconstruction kernel's name.")
      .def_property_readonly("orientation",
                             [](const IsoSmurf& s) { return std::string(isoOrientationName(s.options().orientation)); },
                             "\"density\" or \"level-set\": which side is inside.");
}

void bindStreams(py::module_& m) {
  py::class_<VectVolData, std::shared_ptr<VectVolData>>(m, "VectorField", py::dynamic_attr(), R"doc(
A vector field: samples on a regular or curvilinear grid, or a built-in analytic flow.)doc")
      .def("__repr__", [](const VectVolData& v) { return "<smurf.VectorField '" + v.name() + "'>"; })
      .def_property_readonly("name", &VectVolData::name, "The field's name.")
      .def_property_readonly("bounds", [](const VectVolData& v) { return boundsArray(v.bounds()); },
                             "(2, 3) array: the domain's box.")
      .def_static("builtin", [](const std::string& name) { return std::shared_ptr<VectVolData>(VectVolData::builtin(name)); },
                  py::arg("name"), "A built-in analytic flow: abc, lorenz, screw, saddle.")
      .def_static("builtin_names", &VectVolData::builtinNames, "The names builtin() knows.");
  m.def("read_vector_field", [](const std::filesystem::path& path, const std::filesystem::path& q) {
    if (!q.empty()) return std::shared_ptr<VectVolData>(readPlot3d(path, q));
    return std::shared_ptr<VectVolData>(readVectorField(path));
  }, py::arg("path"), py::arg("q") = std::filesystem::path(), R"doc(
Reads a vector field: VTK legacy (.vtk, structured points or curvilinear structured grid), VTK
XML (.vti image data, .vts curvilinear structured grid), or
PLOT3D with the grid file as path and the Q file as q.)doc");

  py::class_<StreamSmurf, Smurf, std::shared_ptr<StreamSmurf>>(m, "StreamSmurf", py::dynamic_attr(), R"doc(
The stream surface of a flow: the streamlines from a seed polyline, integrated for `time`.

StreamSmurf(flow, seed, time, seeds=32, refine_hits=True): flow is a VectorField or the name
of a built-in flow; seed is an (M, 3) polyline (M >= 2); seeds the streamlines started on it
(more are inserted where they diverge).)doc")
      .def(py::init([](py::object flow, py::handle seed, double time, int seeds, bool refine) {
             std::shared_ptr<VectVolData> field;
             if (py::isinstance<py::str>(flow)) field = VectVolData::builtin(flow.cast<std::string>());
             else field = flow.cast<std::shared_ptr<VectVolData>>();
             std::vector<Vec3> points = rows3(seed, "seed");
             if (points.size() < 2) throw py::value_error("seed: expected at least two points");
             StreamSmurfOptions o;
             o.surface.maxTime = time;
             o.surface.seeds = seeds;
             o.refineHits = refine;
             py::gil_scoped_release release;  // integrating the surface takes a while
             return StreamSmurf::create(std::move(field), SeedCurve::polyline(std::move(points)), o);
           }),
           py::arg("flow"), py::arg("seed"), py::arg("time"), py::arg("seeds") = 32, py::arg("refine_hits") = true);
}

void bindSets(py::module_& m) {
  py::class_<SmurfSet, Smurf, std::shared_ptr<SmurfSet>>(m, "SmurfSet", py::dynamic_attr(), R"doc(
Several surfaces as one: hit lists merge the members' (sorted by t), and each hit's `member`
says whose it is.

SmurfSet(surfaces, ids=None): ids name the members (default "0", "1", ...).)doc")
      .def(py::init([](const std::vector<std::shared_ptr<Smurf>>& surfaces, std::optional<std::vector<std::string>> ids) {
             if (ids && ids->size() != surfaces.size()) {
               throw py::value_error("ids: " + std::to_string(ids->size()) + " names for " +
                                     std::to_string(surfaces.size()) + " surfaces");
             }
             std::vector<SmurfSet::Member> members;
             for (std::size_t i = 0; i < surfaces.size(); ++i) {
               if (!surfaces[i]) throw py::type_error("surfaces[" + std::to_string(i) + "] is None");
               members.push_back({surfaces[i], ids ? (*ids)[i] : std::to_string(i)});
             }
             return SmurfSet::create(std::move(members));
           }),
           py::arg("surfaces"), py::arg("ids") = py::none())
      .def("__len__", &SmurfSet::size, "The number of members.")
      .def_property_readonly("ids", [](const SmurfSet& s) {
        std::vector<std::string> ids;
        for (std::size_t i = 0; i < s.size(); ++i) ids.push_back(s.id(i));
        return ids;
      }, "The members' names, in member order (the `member` of a hit indexes them).");
}

}  // namespace

void bindSurfaces(py::module_& m) {
  bindSmurf(m);
  bindAnalytic(m);
  bindMesh(m);
  bindVolumes(m);
  bindStreams(m);
  bindSets(m);
}

}  // namespace smurf::python
