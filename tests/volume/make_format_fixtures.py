#!/usr/bin/python3
"""Writes the small volume files of data/formats/ with other projects' writers (nibabel for
NIfTI, VTK for MetaImage and VTK XML, pydicom and GDCM's gdcmconv for DICOM, pyopenvdb for
OpenVDB) and, in expected.json (expected_vdb.json for the sparse grids), those projects' own reading of
each file: the index-to-world matrix and every voxel value. The reader tests compare smurf's
reading with these, so each format is checked against an independent implementation.

Run by developers when a fixture is added (Debian: python3-nibabel python3-vtk9
python3-pydicom libgdcm-tools libopenjp2-tools python3-openvdb):
    /usr/bin/python3 tests/volume/make_format_fixtures.py data/formats [MAKER ...]
(MAKER: a function below, such as dicom_more_syntaxes; all of them by default).
The tests only read the committed files; they need neither package.
"""
import json
import math
import os
import sys

import numpy as np

out = sys.argv[1] if len(sys.argv) > 1 else "data/formats"
os.makedirs(out, exist_ok=True)
expected = {}

SIZE = (5, 4, 3)  # x fastest in the files


def field(dtype, offset=0.0):
    """v(i, j, k) = i + 10 j + 100 k (+ offset), as an array indexed [i, j, k]."""
    i, j, k = np.meshgrid(*[np.arange(n) for n in SIZE], indexing="ij")
    return (i + 10 * j + 100 * k + offset).astype(dtype)


def rotation(axis, degrees):
    a = np.asarray(axis, float) / np.linalg.norm(axis)
    t = math.radians(degrees)
    k = np.array([[0, -a[2], a[1]], [a[2], 0, -a[0]], [-a[1], a[0], 0]])
    return np.eye(3) + math.sin(t) * k + (1 - math.cos(t)) * k @ k


def affine(linear, origin):
    m = np.eye(4)
    m[:3, :3] = linear
    m[:3, 3] = origin
    return m


def record(name, world, values):
    """world: 4x4 index-to-world matrix; values: array [i, j, k] as the other project reads it."""
    expected[name] = {
        "size": list(SIZE),
        "index_to_world": [[float(x) for x in row] for row in world[:3]],
        "values_x_fastest": [float(v) for v in np.asarray(values, float).transpose(2, 1, 0).ravel()],
    }


def nifti():
    import nibabel as nib

    spacing = np.diag([0.8, 1.1, 1.7])
    rot = rotation((1, 2, 3), 30)
    shear = np.array([[1, 0.25, 0], [0, 1, -0.1], [0, 0, 1]])
    # 1. NIfTI-1 .nii.gz, int16, a sheared sform (code 2) beside a different qform (code 1):
    #    the sform wins.
    img = nib.Nifti1Image(field(np.int16), None)
    img.set_qform(affine(rot @ spacing, (5, -3, 2)), code=1)
    img.set_sform(affine(rot @ shear @ spacing, (-12.5, 30.25, 7)), code=2)
    nib.save(img, os.path.join(out, "nifti1_int16_sform.nii.gz"))
    back = nib.load(os.path.join(out, "nifti1_int16_sform.nii.gz"))
    record("nifti1_int16_sform.nii.gz", back.affine, back.get_fdata())
    # 2. NIfTI-1 .nii, big-endian uint16, qform only with a mirrored k axis (qfac -1),
    #    scl_slope 2 and scl_inter -5.
    hdr = nib.Nifti1Header(endianness=">")
    img = nib.Nifti1Image(field(np.uint16), None, hdr)
    mirror = rotation((0, 0, 1), 90) @ np.diag([1, 1, -1])
    img.set_qform(affine(mirror @ np.diag([0.5, 0.75, 2.0]), (100, -50, 25)), code=1)
    img.set_sform(None, code=0)
    img.header.set_slope_inter(2.0, -5.0)
    img.set_data_dtype(np.dtype(">u2"))
    nib.save(img, os.path.join(out, "nifti1_uint16be_qform.nii"))
    back = nib.load(os.path.join(out, "nifti1_uint16be_qform.nii"))
    record("nifti1_uint16be_qform.nii", back.affine, back.get_fdata())
    # 3. NIfTI-2, float64, an oblique sform.
    img = nib.Nifti2Image(field(np.float64, 0.5), affine(rotation((0, 1, 1), -40) @ spacing, (1, 2, 3)))
    nib.save(img, os.path.join(out, "nifti2_float64.nii"))
    back = nib.load(os.path.join(out, "nifti2_float64.nii"))
    record("nifti2_float64.nii", back.affine, back.get_fdata())
    # 4. A NIfTI-1 pair (.hdr + .img), uint8, axis-aligned scaling only (no qform or sform).
    img = nib.Nifti1Pair(field(np.uint8), None)
    img.set_qform(None, code=0)
    img.set_sform(None, code=0)
    img.header.set_zooms((1.5, 2.0, 2.5))
    nib.save(img, os.path.join(out, "pair_uint8.hdr"))
    back = nib.load(os.path.join(out, "pair_uint8.hdr"))
    record("pair_uint8.hdr", back.affine, back.get_fdata())


def vtk_image(values, spacing, origin):
    import vtk
    from vtk.util import numpy_support

    image = vtk.vtkImageData()
    image.SetDimensions(*SIZE)
    image.SetSpacing(*spacing)
    image.SetOrigin(*origin)
    flat = np.ascontiguousarray(values.transpose(2, 1, 0).ravel())
    array = numpy_support.numpy_to_vtk(flat, deep=True)
    array.SetName("density")
    image.GetPointData().SetScalars(array)
    return image


def metaimage():
    import vtk
    from vtk.util import numpy_support

    spacing, origin = (0.5, 0.25, 2.0), (-1.0, 2.0, 3.5)
    for name, dtype, compress in (("meta_short.mhd", np.int16, False), ("meta_float_zlib.mha", np.float32, True)):
        image = vtk_image(field(dtype, 0.25 if dtype == np.float32 else 0), spacing, origin)
        w = vtk.vtkMetaImageWriter()
        w.SetFileName(os.path.join(out, name))
        if name.endswith(".mhd"):
            w.SetRAWFileName(os.path.join(out, name[:-4] + ".raw"))
        w.SetCompression(compress)
        w.SetInputData(image)
        w.Write()
        r = vtk.vtkMetaImageReader()
        r.SetFileName(os.path.join(out, name))
        r.Update()
        img = r.GetOutput()
        world = affine(np.diag(img.GetSpacing()), img.GetOrigin())
        values = numpy_support.vtk_to_numpy(img.GetPointData().GetScalars()).reshape(SIZE[::-1]).transpose(2, 1, 0)
        record(name, world, values)


def vtk_xml():
    import vtk
    from vtk.util import numpy_support

    def oblique_image(dtype):
        image = vtk_image(field(dtype, 0.5 if dtype in (np.float32, np.float64) else 0), (0.5, 0.75, 1.25), (3, -2, 1))
        image.SetExtent(2, 2 + SIZE[0] - 1, -1, -1 + SIZE[1] - 1, 5, 5 + SIZE[2] - 1)  # an extent not at 0
        m = vtk.vtkMatrix3x3()
        linear = rotation((1, -2, 2), 35)
        for r in range(3):
            for c in range(3):
                m.SetElement(r, c, linear[r, c])
        image.SetDirectionMatrix(m)
        return image

    def index_to_world(image):
        e = image.GetExtent()
        def at(i, j, k):
            p = [0.0, 0.0, 0.0]
            image.TransformIndexToPhysicalPoint(e[0] + i, e[2] + j, e[4] + k, p)
            return np.array(p)
        o = at(0, 0, 0)
        return affine(np.column_stack([at(1, 0, 0) - o, at(0, 1, 0) - o, at(0, 0, 1) - o]), o)

    variants = (  # name, dtype, data mode, compressed, byte order, header type, encode appended, pieces
        ("vti_ascii.vti", np.int16, "Ascii", False, "Little", "UInt32", False, 1),
        ("vti_binary.vti", np.float32, "Binary", False, "Little", "UInt32", False, 1),
        ("vti_binary_zlib.vti", np.float64, "Binary", True, "Little", "UInt64", False, 1),
        ("vti_appended_raw.vti", np.uint16, "Appended", False, "Little", "UInt64", False, 1),
        ("vti_appended_zlib_be.vti", np.int32, "Appended", True, "Big", "UInt32", False, 1),
        ("vti_appended_base64_zlib.vti", np.float32, "Appended", True, "Little", "UInt64", True, 1),
        ("vti_binary_be_pieces.vti", np.uint8, "Binary", False, "Big", "UInt64", False, 3),
    )
    for name, dtype, mode, compressed, order, header, encode, pieces in variants:
        image = oblique_image(dtype)
        w = vtk.vtkXMLImageDataWriter()
        w.SetFileName(os.path.join(out, name))
        w.SetInputData(image)
        getattr(w, "SetDataModeTo" + mode)()
        w.SetCompressorTypeToZLib() if compressed else w.SetCompressorTypeToNone()
        if compressed:
            w.SetBlockSize(64)  # several blocks, the last one short
        getattr(w, "SetByteOrderTo" + order + "Endian")()
        getattr(w, "SetHeaderTypeTo" + header)()
        w.SetEncodeAppendedData(encode)
        w.SetNumberOfPieces(pieces)
        w.Write()
        r = vtk.vtkXMLImageDataReader()
        r.SetFileName(os.path.join(out, name))
        r.Update()
        img = r.GetOutput()
        values = numpy_support.vtk_to_numpy(img.GetPointData().GetScalars()).reshape(SIZE[::-1]).transpose(2, 1, 0)
        record(name, index_to_world(img), values)

    # Curvilinear grids with vectors: a bent grid x = (i + 0.1 j^2, j + 0.05 i k, k) and the
    # velocity (1 + x_i, 2 j, -k) per point.
    for name, mode, compressed in (("vts_appended_zlib.vts", "Appended", True), ("vts_ascii.vts", "Ascii", False)):
        points = vtk.vtkPoints()
        vectors = []
        for k in range(SIZE[2]):
            for j in range(SIZE[1]):
                for i in range(SIZE[0]):
                    points.InsertNextPoint(i + 0.1 * j * j, j + 0.05 * i * k, k)
                    vectors.append((1 + i * 0.5, 2.0 * j, -1.0 * k))
        grid = vtk.vtkStructuredGrid()
        grid.SetDimensions(*SIZE)
        grid.SetPoints(points)
        array = numpy_support.numpy_to_vtk(np.array(vectors, np.float32), deep=True)
        array.SetName("velocity")
        grid.GetPointData().SetVectors(array)
        pressure = numpy_support.numpy_to_vtk(np.arange(len(vectors), dtype=np.float32), deep=True)
        pressure.SetName("pressure")
        grid.GetPointData().AddArray(pressure)
        w = vtk.vtkXMLStructuredGridWriter()
        w.SetFileName(os.path.join(out, name))
        w.SetInputData(grid)
        getattr(w, "SetDataModeTo" + mode)()
        w.SetCompressorTypeToZLib() if compressed else w.SetCompressorTypeToNone()
        w.Write()
        r = vtk.vtkXMLStructuredGridReader()
        r.SetFileName(os.path.join(out, name))
        r.Update()
        g = r.GetOutput()
        expected_vectors[name] = {
            "size": list(SIZE),
            "points_x_fastest": [float(x) for x in numpy_support.vtk_to_numpy(g.GetPoints().GetData()).ravel()],
            "vectors_x_fastest": [float(x) for x in numpy_support.vtk_to_numpy(g.GetPointData().GetVectors()).ravel()],
        }


def vtk_polydata():
    import vtk
    from vtk.util import numpy_support

    sphere = vtk.vtkSphereSource()
    sphere.SetThetaResolution(8)
    sphere.SetPhiResolution(6)
    sphere.Update()
    mesh = sphere.GetOutput()
    height = numpy_support.numpy_to_vtk(numpy_support.vtk_to_numpy(mesh.GetPoints().GetData())[:, 2].copy(), deep=True)
    height.SetName("height")
    mesh.GetPointData().AddArray(height)
    lines = vtk.vtkCellArray()
    lines.InsertNextCell(3, [0, 2, 3])
    mesh.SetLines(lines)
    for name, mode, compressed in (("vtp_appended_zlib.vtp", "Appended", True), ("vtp_binary.vtp", "Binary", False)):
        w = vtk.vtkXMLPolyDataWriter()
        w.SetFileName(os.path.join(out, name))
        w.SetInputData(mesh)
        getattr(w, "SetDataModeTo" + mode)()
        w.SetCompressorTypeToZLib() if compressed else w.SetCompressorTypeToNone()
        w.Write()
        r = vtk.vtkXMLPolyDataReader()
        r.SetFileName(os.path.join(out, name))
        r.Update()
        g = r.GetOutput()
        polys = []
        ids = vtk.vtkIdList()
        g.GetPolys().InitTraversal()
        while g.GetPolys().GetNextCell(ids):
            polys.append([ids.GetId(k) for k in range(ids.GetNumberOfIds())])
        expected_polydata[name] = {
            "points": [float(x) for x in numpy_support.vtk_to_numpy(g.GetPoints().GetData()).ravel()],
            "polys": polys,
            "lines": [[0, 2, 3]],
            "height": [float(x) for x in numpy_support.vtk_to_numpy(g.GetPointData().GetArray("height"))],
            "Normals": [float(x) for x in numpy_support.vtk_to_numpy(g.GetPointData().GetArray("Normals")).ravel()],
        }


def ct_dataset(sop_class, study):
    """A pydicom data set of a CT image of class `sop_class` in `study`, explicit VR little
    endian, with its own instance UID."""
    from pydicom.dataset import Dataset, FileMetaDataset
    from pydicom.uid import ExplicitVRLittleEndian, generate_uid

    meta = FileMetaDataset()
    meta.MediaStorageSOPClassUID = sop_class
    meta.MediaStorageSOPInstanceUID = generate_uid(prefix="1.2.826.0.1.3680043.10.1234.")
    meta.TransferSyntaxUID = ExplicitVRLittleEndian
    ds = Dataset()
    ds.file_meta = meta
    ds.SOPClassUID = meta.MediaStorageSOPClassUID
    ds.SOPInstanceUID = meta.MediaStorageSOPInstanceUID
    ds.Modality = "CT"
    ds.PatientName = "Phantom^Fixture"
    ds.StudyInstanceUID = study
    return ds


def dicom():
    """A CT series of 5 oblique slices (6 columns x 4 rows, int16, rescale slope 2, intercept
    -1024), written slice by slice with pydicom; then the same series converted by GDCM's
    gdcmconv to JPEG-LS, RLE and lossless JPEG (process 14). The expected world positions follow the standard's
    formula: P(c, r) = ImagePositionPatient + X * colSpacing * c + Y * rowSpacing * r, with X, Y
    the ImageOrientationPatient's row and column directions and PixelSpacing = (row spacing,
    column spacing)."""
    import subprocess
    from pydicom.uid import generate_uid

    cols, rows, slices = 6, 4, 5
    X = rotation((0, 0, 1), 20) @ np.array([1.0, 0, 0])
    Y = rotation((0, 0, 1), 20) @ rotation((1, 0, 0), 10) @ np.array([0, 1.0, 0])
    normal = np.cross(X, Y)
    row_spacing, col_spacing, slice_spacing = 0.7, 0.45, 1.25
    origin = np.array([-30.0, 12.5, 100.0])
    study = generate_uid(prefix="1.2.826.0.1.3680043.10.1234.")
    stored = np.zeros((slices, rows, cols), np.int16)
    # The series, written in a shuffled order with names that do not sort by position (the
    # reader sorts); two slices of another series (for the reader's mixed-series error); and
    # the series of a tilted gantry, each slice shifted 0.3 mm along the column direction.
    tilt = 0.3
    for folder, order, shift in (("dicom_ct", (3, 0, 4, 1, 2), 0.0), ("dicom_other_series", (0, 1), 0.0),
                                 ("dicom_tilted", (4, 2, 0, 1, 3), tilt)):
        series = generate_uid(prefix="1.2.826.0.1.3680043.10.1234.")
        folder = os.path.join(out, folder)
        os.makedirs(folder, exist_ok=True)
        for n, k in enumerate(order):
            ds = ct_dataset("1.2.840.10008.5.1.4.1.1.2", study)  # CT Image Storage
            ds.SeriesInstanceUID = series
            ds.InstanceNumber = n + 1
            ds.ImagePositionPatient = [float(v) for v in origin + normal * slice_spacing * k + Y * shift * k]
            ds.ImageOrientationPatient = [float(v) for v in np.concatenate([X, Y])]
            ds.PixelSpacing = [row_spacing, col_spacing]
            ds.SliceThickness = 5.0  # deliberately wrong, as scanners often write it
            ds.Rows, ds.Columns = rows, cols
            ds.SamplesPerPixel = 1
            ds.PhotometricInterpretation = "MONOCHROME2"
            ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 1
            ds.RescaleSlope, ds.RescaleIntercept = 2, -1024
            r, c = np.meshgrid(np.arange(rows), np.arange(cols), indexing="ij")
            image = (c + 10 * r + 100 * k - 40).astype(np.int16)
            stored[k] = image
            ds.PixelData = image.tobytes()
            ds.is_little_endian, ds.is_implicit_VR = True, False
            ds.save_as(os.path.join(folder, "IM%04d" % (7 * n + 3)), write_like_original=False)
    world = affine(np.column_stack([X * col_spacing, Y * row_spacing, normal * slice_spacing]), origin)
    values = (2.0 * stored - 1024).transpose(2, 1, 0)  # [c, r, k]: x fastest
    global SIZE
    size, SIZE = SIZE, (cols, rows, slices)
    folder = os.path.join(out, "dicom_ct")
    for name, option in (("dicom_ct", None), ("dicom_ct_jpegls", "--jpegls"), ("dicom_ct_rle", "--rle"),
                         ("dicom_ct_jpeg", "--jpeg")):
        if option:
            target = os.path.join(out, name)
            os.makedirs(target, exist_ok=True)
            for f in sorted(os.listdir(folder)):
                subprocess.run(["gdcmconv", option, os.path.join(folder, f), os.path.join(target, f)], check=True)
        record(name, world, values)
    record("dicom_tilted", affine(np.column_stack([X * col_spacing, Y * row_spacing, normal * slice_spacing + Y * tilt]),
                                  origin), values)
    SIZE = size


def dicom_more_syntaxes():
    """The committed dicom_ct series in two more transfer syntaxes, written from pydicom's
    reading of it: lossless JPEG 2000 (each slice's stored values encoded by OpenJPEG's
    opj_compress, 2 resolution levels for the 6 x 4 image; gdcmconv --j2k crashes on it) and
    deflated explicit VR little endian (pydicom). Their expected values are dicom_ct's."""
    import subprocess
    import tempfile
    import pydicom
    from pydicom.encaps import encapsulate
    from pydicom.uid import DeflatedExplicitVRLittleEndian, JPEG2000Lossless

    source = os.path.join(out, "dicom_ct")
    for name in ("dicom_ct_j2k", "dicom_ct_deflated"):
        os.makedirs(os.path.join(out, name), exist_ok=True)
    with tempfile.TemporaryDirectory() as tmp:
        for f in sorted(os.listdir(source)):
            ds = pydicom.dcmread(os.path.join(source, f))
            ds.file_meta.TransferSyntaxUID = DeflatedExplicitVRLittleEndian
            ds.save_as(os.path.join(out, "dicom_ct_deflated", f), write_like_original=False)
            ds = pydicom.dcmread(os.path.join(source, f))
            raw, j2k = os.path.join(tmp, f + ".rawl"), os.path.join(tmp, f + ".j2k")
            with open(raw, "wb") as r:
                r.write(ds.pixel_array.astype("<i2").tobytes())
            subprocess.run(["opj_compress", "-i", raw, "-o", j2k, "-F", "%d,%d,1,16,s" % (ds.Columns, ds.Rows), "-n", "2"],
                           check=True, stdout=subprocess.DEVNULL)
            with open(j2k, "rb") as c:
                ds.PixelData = encapsulate([c.read()])
            ds["PixelData"].is_undefined_length = True
            ds["PixelData"].VR = "OB"
            ds.file_meta.TransferSyntaxUID = JPEG2000Lossless
            ds.save_as(os.path.join(out, "dicom_ct_j2k", f), write_like_original=False)
    for name in ("dicom_ct_j2k", "dicom_ct_deflated"):
        expected[name] = expected["dicom_ct"]


def dicom_enhanced():
    """The dicom_ct series as one Enhanced CT image (multi-frame, PS3.3 C.7.6.16 functional
    groups), written with pydicom from its reading of dicom_ct: the orientation, pixel spacing and
    rescale in the shared groups, each frame's ImagePositionPatient in its own per-frame group;
    the frames stored in dicom_ct's file order (not by position), so the reader must sort them.
    Its expected values are dicom_ct's. Also a copy whose rescale is per frame (slope 2,
    intercept -1024 + 10 k for frame k), for which the expected values follow."""
    import pydicom
    from pydicom.dataset import Dataset
    from pydicom.sequence import Sequence
    from pydicom.uid import generate_uid

    source = os.path.join(out, "dicom_ct")
    slices = [pydicom.dcmread(os.path.join(source, f)) for f in sorted(os.listdir(source))]
    first = slices[0]
    for name, per_frame_rescale in (("dicom_enhanced", False), ("dicom_enhanced_rescale", True)):
        ds = ct_dataset("1.2.840.10008.5.1.4.1.1.2.1", first.StudyInstanceUID)  # Enhanced CT Image Storage
        ds.SeriesInstanceUID = generate_uid(prefix="1.2.826.0.1.3680043.10.1234.")
        ds.InstanceNumber = 1
        ds.ImageType = ["ORIGINAL", "PRIMARY", "AXIAL", "NONE"]
        ds.NumberOfFrames = len(slices)
        ds.Rows, ds.Columns = first.Rows, first.Columns
        ds.SamplesPerPixel = 1
        ds.PhotometricInterpretation = "MONOCHROME2"
        ds.BitsAllocated, ds.BitsStored, ds.HighBit, ds.PixelRepresentation = 16, 16, 15, 1
        shared = Dataset()
        measures = Dataset()
        measures.PixelSpacing = first.PixelSpacing
        measures.SliceThickness = first.SliceThickness
        shared.PixelMeasuresSequence = Sequence([measures])
        orientation = Dataset()
        orientation.ImageOrientationPatient = first.ImageOrientationPatient
        shared.PlaneOrientationSequence = Sequence([orientation])
        if not per_frame_rescale:
            rescale = Dataset()
            rescale.RescaleSlope, rescale.RescaleIntercept, rescale.RescaleType = 2, -1024, "HU"
            shared.PixelValueTransformationSequence = Sequence([rescale])
        ds.SharedFunctionalGroupsSequence = Sequence([shared])
        frames = []
        for k, sl in enumerate(slices):
            group = Dataset()
            position = Dataset()
            position.ImagePositionPatient = sl.ImagePositionPatient
            group.PlanePositionSequence = Sequence([position])
            content = Dataset()
            content.InStackPositionNumber = k + 1
            group.FrameContentSequence = Sequence([content])
            if per_frame_rescale:
                rescale = Dataset()
                rescale.RescaleSlope, rescale.RescaleIntercept, rescale.RescaleType = 2, -1024 + 10 * k, "HU"
                group.PixelValueTransformationSequence = Sequence([rescale])
            frames.append(group)
        ds.PerFrameFunctionalGroupsSequence = Sequence(frames)
        ds.PixelData = b"".join(sl.pixel_array.astype("<i2").tobytes() for sl in slices)
        ds.is_little_endian, ds.is_implicit_VR = True, False
        os.makedirs(os.path.join(out, name), exist_ok=True)
        ds.save_as(os.path.join(out, name, "ENHANCED"), write_like_original=False)
    expected["dicom_enhanced"] = expected["dicom_ct"]
    # Per-frame intercepts: frame k (file order) is dicom_ct's slice file k; its values shift by 10 k.
    normal = np.cross(np.array(first.ImageOrientationPatient[:3], float), np.array(first.ImageOrientationPatient[3:], float))
    along = [float(np.dot(np.array(sl.ImagePositionPatient, float), normal)) for sl in slices]
    order = np.argsort(along)  # the grid's slice index -> the frame
    e = dict(expected["dicom_ct"])
    cols, rows = first.Columns, first.Rows
    values = np.array(e["values_x_fastest"]).reshape(len(slices), rows, cols)
    for z, k in enumerate(order):
        values[z] += 10 * k
    e["values_x_fastest"] = [float(v) for v in values.ravel()]
    expected["dicom_enhanced_rescale"] = e


def openvdb():
    """A float grid on an oblique, sheared lattice (every voxel of SIZE stored, the background -1
    elsewhere) and OpenVDB's own level set of a sphere; pyopenvdb reads back the map and the
    values."""
    import pyopenvdb as vdb

    linear = rotation((2, -1, 1), 40) @ np.array([[1, 0.2, 0], [0, 1, 0.15], [0, 0, 1]]) @ np.diag([0.7, 0.9, 1.3])
    world = affine(linear, (1.5, -2.0, 0.5))
    grid = vdb.FloatGrid(-1.0)
    grid.copyFromArray(field(np.float32, 0.5), ijk=(0, 0, 0), tolerance=0)
    grid.transform = vdb.createLinearTransform(world.T.tolist())  # OpenVDB maps row vectors
    grid.name = "field"
    sphere = vdb.createLevelSetSphere(radius=1.25, center=(0.5, -0.25, 1.0), voxelSize=0.25, halfWidth=2.0)
    sphere.name = "sphere"
    vdb.write(os.path.join(out, "vdb_sheared.vdb"), grids=[grid])
    vdb.write(os.path.join(out, "vdb_sphere_levelset.vdb"), grids=[sphere])
    for name, g in (("vdb_sheared.vdb", "field"), ("vdb_sphere_levelset.vdb", "sphere")):
        back = vdb.read(os.path.join(out, name), g)
        acc = back.getConstAccessor()
        lo, hi = back.evalActiveVoxelBoundingBox()
        m = np.eye(4)
        for a in range(3):
            step = np.array(back.transform.indexToWorld(tuple(int(a == b) for b in range(3)))) - np.array(back.transform.indexToWorld((0, 0, 0)))
            m[:3, a] = step
        m[:3, 3] = back.transform.indexToWorld((0, 0, 0))
        expected_vdb[name] = {
            "grid": g, "level_set": str(back.gridClass) == "level set", "background": float(back.background),
            "index_to_world": [[float(x) for x in row] for row in m[:3]],
            "box": [list(lo), list(hi)],
            "values_x_fastest": [float(acc.getValue((i, j, k))) for k in range(lo[2], hi[2] + 1)
                                 for j in range(lo[1], hi[1] + 1) for i in range(lo[0], hi[0] + 1)],
        }


expected_vectors = {}
expected_polydata = {}
expected_vdb = {}

if __name__ == "__main__":
    # Fixtures by name after the folder (all of them by default); those not named keep their
    # committed files and expected values.
    makers = {f.__name__: f for f in (nifti, metaimage, vtk_xml, vtk_polydata, dicom, dicom_more_syntaxes, dicom_enhanced, openvdb)}
    chosen = sys.argv[2:] or list(makers)
    if sys.argv[2:]:
        for name, table in (("expected.json", expected), ("expected_vectors.json", expected_vectors),
                            ("expected_polydata.json", expected_polydata), ("expected_vdb.json", expected_vdb)):
            with open(os.path.join(out, name)) as f:
                table.update(json.load(f))
    for name in chosen:
        makers[name]()
    for name, table in (("expected_vectors.json", expected_vectors), ("expected_polydata.json", expected_polydata),
                        ("expected_vdb.json", expected_vdb)):
        with open(os.path.join(out, name), "w") as f:
            json.dump(table, f, indent=1)
            f.write("\n")
    with open(os.path.join(out, "expected.json"), "w") as f:
        json.dump(expected, f, indent=1)
        f.write("\n")
    print("wrote", ", ".join(sorted(expected)), "to", out)
