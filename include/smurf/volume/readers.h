#pragma once
/// @file
/// Readers and writers of volume data: scalar volumes (NRRD, NIfTI-1/2, MetaImage, VTK legacy
/// STRUCTURED_POINTS, VTK XML ImageData, DICOM series, plain raw) and vector fields (VTK legacy
/// STRUCTURED_POINTS / STRUCTURED_GRID, VTK XML ImageData / StructuredGrid, PLOT3D). They make
/// the data types of scal_vol_data.h and vect_vol_data.h, which know nothing of files.
///
/// Every reader checks the header against the file before it allocates: a size product
/// that overflows, a file shorter or longer than the header says, an unknown type or
/// encoding are FileErrors naming the file, the field and the problem.
///
/// Scalar volumes keep the file's voxel type when it is an 8- or 16-bit integer or float32
/// (SampledScalVolData::samples().type()): raw, NRRD, NIfTI (unless scl_slope scales the
/// values), MetaImage, VTK legacy and VTK XML files (an ASCII array whose numbers do not fit
/// its declared type: float). Wider types and scaled NIfTI values give float; a DICOM series'
/// rescaled integer pixels come in the narrowest 8- or 16-bit type that holds them. The
/// writers write the stored type.

#include <filesystem>
#include <memory>
#include <optional>
#include <string>

#include "smurf/core/poly_data.h"
#include "smurf/core/scalar_types.h"
#include "smurf/volume/scal_vol_data.h"
#include "smurf/volume/vect_vol_data.h"

namespace smurf {

/// The layout of a headerless raw file.
struct RawFormat {
  Grid grid;
  VoxelType type = VoxelType::UInt8;
  Endian endian = Endian::Little;
  std::size_t headerBytes = 0;  ///< bytes to skip before the data
};

/// Parses the command-line form "SXxSYxSZ:TYPE[:ENDIAN][:DX,DY,DZ]", e.g.
/// "301x324x56:uint8:little:1,1,1.4"; throws InvalidArgument naming the part that is wrong.
RawFormat parseRawFormat(const std::string& spec);

/// A raw file with the given layout; its size must be exactly headerBytes + the data.
std::shared_ptr<SampledScalVolData> readRaw(const std::filesystem::path& path, const RawFormat& format);

/// A NRRD file (attached or detached header; encodings raw and gzip; fields dimension,
/// type, sizes, endian, encoding, spacings or space directions (any orientation: the grid's
/// direction), space origin, byte skip, data file / datafile).
std::shared_ptr<SampledScalVolData> readNrrd(const std::filesystem::path& path);

/// A VTK legacy file with DATASET STRUCTURED_POINTS and POINT_DATA SCALARS (ASCII or
/// BINARY). `field` picks a SCALARS array by name; empty takes the first.
std::shared_ptr<SampledScalVolData> readVtkScalars(const std::filesystem::path& path,
                                            const std::string& field = "");

/// A NIfTI-1 or NIfTI-2 image: a single file (.nii, or gzip-compressed .nii.gz) or a header and
/// image pair (.hdr / .img, either name given; .img.gz too), either byte order, every integer
/// and float datatype (uint8 ... uint64, float32, float64). Each value is scl_slope * stored +
/// scl_inter when scl_slope is non-zero (NaN or 0: the stored value). World coordinates are the
/// file's (NIfTI's RAS+ millimetres): the sform when sform_code > 0, else the qform when
/// qform_code > 0 (quaternion, offsets, pixdim and qfac), else pixdim's scaling from the origin
/// (NIfTI's "method 1"), the order nibabel applies. The image is 3D, or a 4D time series of
/// dim[4] volumes of which `volume` (from 0) is read; -1, the default, takes the only one (a
/// series is then a FileError naming dim[4] and its count). dim[5..7] must be 1 (vector
/// images are not read), every size at least 2. A compressed series is inflated to its end
/// (the volumes before and after the one read are dropped as they come).
std::shared_ptr<SampledScalVolData> readNifti(const std::filesystem::path& path, int volume = -1);
/// Writes a NIfTI-1 file (.nii, or .nii.gz compressed) in the samples' stored type, atomically: the grid's
/// index-to-world map as the sform (sform_code 1, "scanner"), and as the qform too when the
/// direction is a rotation or a mirrored one (within 1e-6); the header's numbers are float32,
/// as NIfTI-1 stores them.
void writeNifti(const SampledScalVolData& volume, const std::filesystem::path& path);

/// A MetaImage (ITK's format): a .mha with the data after its header (ElementDataFile = LOCAL)
/// or a .mhd whose ElementDataFile names the data file, a list of slice files (LIST) or a
/// printf pattern of them ("slice%03d.raw 1 40 1"). Fields: NDims 3, DimSize, ElementType
/// (MET_CHAR ... MET_ULONG_LONG, MET_FLOAT, MET_DOUBLE), ElementSpacing (or ElementSize),
/// Offset (or Position, Origin), TransformMatrix (or Rotation, Orientation: the world
/// direction of index axis 0, then 1, then 2, as ITK writes it), BinaryDataByteOrderMSB (or
/// ElementByteOrderMSB), CompressedData (zlib), HeaderSize (-1: the data ends the file),
/// BinaryData (False: the values as ASCII decimal numbers, each of the element type),
/// ElementNumberOfChannels 1. World coordinates are the file's (ITK's LPS for medical images).
std::shared_ptr<SampledScalVolData> readMetaImage(const std::filesystem::path& path);
/// Writes a .mha (data after the header) in the samples' stored type, little endian, zlib-compressed when
/// `compress`, atomically.
void writeMetaImage(const SampledScalVolData& volume, const std::filesystem::path& path, bool compress = false);

/// The point-data array `field` of a VTK XML ImageData file (.vti): by name, else the active
/// scalars, else the first one-component array. ASCII, base64 ("binary") and appended data
/// (raw or base64), zlib-compressed or not, either byte order, UInt32 or UInt64 headers, every
/// numeric type; the Direction matrix; several pieces assembled over the WholeExtent. Uses
/// expat for the XML (not VTK). FileError naming the file, the element and the problem.
std::shared_ptr<SampledScalVolData> readVtiScalars(const std::filesystem::path& path, const std::string& field = "");

/// A DICOM series: the images of one folder (one SeriesInstanceUID; files without the DICM
/// mark after the 128-byte preamble, such as notes, are passed over; a DICOM file that cannot
/// be read is an error), decoded by GDCM (every transfer syntax it decodes: JPEG,
/// JPEG-LS, JPEG 2000, RLE, deflate), sorted by position along the slices' normal, each value
/// RescaleSlope * stored + RescaleIntercept. The slice step comes from the positions
/// (SliceThickness is not trusted) and must be even: a missing or repeated slice is a
/// FileError naming the two files around the gap. A tilted gantry's shear is kept (the grid's
/// third axis follows the positions). A multi-frame image (Enhanced CT or MR, PS3.3 C.7.6.16)
/// gives one slice per frame, placed by its functional groups (each frame's
/// PlanePositionSequence, the orientation, pixel spacing and rescale per frame or shared); its
/// frames are sorted and checked like files (a FileError names the file and frame), and a
/// folder may hold several such files of one series. World
/// coordinates are DICOM's patient frame (LPS, millimetres). Without GDCM at build time
/// (dicomSupported() false) a FileError says how to get it.
///
/// Each file's structure is checked before GDCM reads it (every element inside the file and
/// of a DICOM VR; a deflated data set inflated first; an RLE, JPEG, JPEG-LS or JPEG 2000
/// stream's header against Rows, Columns, SamplesPerPixel and BitsAllocated). GDCM then
/// decodes the series in a child process (fork), so that an assertion inside GDCM, a crash
/// or a decoder busy for more than 60 s on one slice is a FileError naming the file and what
/// GDCM last said, not the end of the caller's process. GDCM's messages do not reach the
/// caller's standard error.
std::shared_ptr<SampledScalVolData> readDicomSeries(const std::filesystem::path& directory);
/// True when smurf was built with GDCM (readDicomSeries works).
bool dicomSupported();

/// By extension: .nrrd / .nhdr, .nii / .nii.gz / .hdr / .img, .mha / .mhd, .vtk, .vti; a
/// directory is a DICOM series; raw files need readRaw.
std::shared_ptr<SampledScalVolData> readVolume(const std::filesystem::path& path);

/// A float (or double, read as float) grid of an OpenVDB file (.vdb): the one named `grid`,
/// else the file's only scalar grid (a file of several is a FileError listing them). Kept sparse (SparseScalVolData: its tree, nothing made
/// dense), with its linear transform (any rotation, scale, shear; a frustum map is a
/// FileError), its background and its class (a level set: levelSet()). A file OpenVDB cannot
/// read, a grid of another value type, non-finite values, a voxel index beyond +-2^23, a
/// format version before 222, a file written without grid offsets (to a stream), and lengths
/// or offsets that run past the file or the grid (checked before OpenVDB reads them) are
/// FileErrors naming the file and the grid. Without OpenVDB at build time (vdbSupported()
/// false) a FileError says how to get it.
std::shared_ptr<SparseScalVolData> readVdb(const std::filesystem::path& path, const std::string& grid = "");
/// True when smurf was built with OpenVDB (readVdb and writeVdb work).
bool vdbSupported();
struct VdbWriteOptions {
  std::string gridName = "density";
  /// The value of every voxel not stored (inactive); unset: the sample at index (0, 0, 0).
  /// Samples equal to it are left out, and blocks of one value become tiles (exactly).
  std::optional<float> background;
  bool levelSet = false;  ///< the grid's class: level set (negative inside) or unknown
};
/// Writes the samples as a sparse OpenVDB float grid (.vdb) with the grid's index-to-world map
/// as its linear transform, atomically. Past the samples the written grid holds the
/// background, where SampledScalVolData repeats its border samples: the two fields agree
/// everywhere when the border samples are the background.
void writeVdb(const SampledScalVolData& volume, const std::filesystem::path& path, const VdbWriteOptions& options = {});

/// Which part of a file readScalarField reads.
struct VolumeSelection {
  std::string grid;  ///< an OpenVDB file's grid by name (empty: the file's only scalar grid)
  int frame = -1;    ///< a NIfTI time series' volume, from 0 (-1: the file's only volume)
};
/// A scalar field by extension: .vdb (readVdb, sparse), else readVolume's formats (dense);
/// `which` picks a grid of an OpenVDB file or a volume of a NIfTI series (for another format
/// either is a FileError).
std::shared_ptr<ScalVolData> readScalarField(const std::filesystem::path& path, const VolumeSelection& which = {});

/// Writes a NRRD file (attached header, raw encoding, the samples' stored type, little endian), atomically
/// (temporary name, then rename). For tests, tools and round trips.
void writeNrrd(const SampledScalVolData& volume, const std::filesystem::path& path);

/// Writes a volume by extension: .nrrd, .nii / .nii.gz, .mha, .vti (compressed where the
/// format allows: .nii.gz, .vti), .vdb (writeVdb's defaults); InvalidArgument for another one.
void writeVolume(const SampledScalVolData& volume, const std::filesystem::path& path);
/// Writes a VTK XML ImageData file (.vti) ParaView opens: the grid (origin, spacing, Direction)
/// and the samples as a point array "values" of their stored type, zlib-compressed when `compress` (not for
/// ASCII), atomically.
void writeVti(const SampledScalVolData& volume, const std::filesystem::path& path,
              VtkXmlFormat format = VtkXmlFormat::Appended, bool compress = true);

/// The VECTORS array `field` (empty: the first) of a VTK legacy STRUCTURED_POINTS or
/// STRUCTURED_GRID (curvilinear) file, ASCII or BINARY. FileError naming the file, the field
/// and the problem otherwise.
std::shared_ptr<SampledVectVolData> readVtkVectors(const std::filesystem::path& path,
                                                   const std::string& field = "");
/// The vectors of a VTK XML file: ImageData (.vti) or StructuredGrid (.vts, curvilinear, with
/// its Points), as readVtiScalars reads arrays (`field` by name, else the active vectors, else
/// the first three-component array).
std::shared_ptr<SampledVectVolData> readVtkXmlVectors(const std::filesystem::path& path, const std::string& field = "");
/// By extension: .vtk (legacy), .vti, .vts.
std::shared_ptr<SampledVectVolData> readVectorField(const std::filesystem::path& path, const std::string& field = "");
/// A PLOT3D whole-grid pair: `xyz` holds ni nj nk (int32) then x, y, z of every point
/// (float32), `q` holds ni nj nk, the four floats mach, alpha, reynolds, time, then density,
/// x/y/z momentum and energy of every point; single block, 3D, no iblank, no Fortran record
/// markers, either byte order (detected from the dimensions); up to 4 KiB of zero padding
/// after the data is accepted. The velocity is momentum / density. FileError naming the file
/// and the field otherwise (sizes are checked against the files before anything is
/// allocated).
std::shared_ptr<SampledVectVolData> readPlot3d(const std::filesystem::path& xyz, const std::filesystem::path& q);
/// Writes vector data on a regular grid as a BINARY VTK legacy STRUCTURED_POINTS file with
/// one VECTORS array named "velocity" (whole or not at all); InvalidArgument for a
/// curvilinear or an oriented grid (the format has no direction matrix).
void writeVtkVectors(const SampledVectVolData& field, const std::filesystem::path& path);
/// Writes vector data as VTK XML: a regular grid as ImageData (.vti), a curvilinear one as a
/// StructuredGrid (.vts) with float64 points; the vectors as the float32 array "velocity".
/// InvalidArgument when the path's extension is the other one of the two.
void writeVtkXmlVectors(const SampledVectVolData& field, const std::filesystem::path& path,
                        VtkXmlFormat format = VtkXmlFormat::Appended, bool compress = true);

}  // namespace smurf
