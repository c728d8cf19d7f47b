#!/usr/bin/python3
"""Makes the sample datasets of data/volumes, data/meshes and data/vectors from Debian 12
packages whose licences allow redistribution (data/README.md lists each file's source and
licence). The files are committed; this script is how they were made and how to check them.

Run by developers (as root, with Debian's python3-numpy, python3-nibabel and python3-vtk9):
    /usr/bin/python3 scripts/make_sample_data.py [DATA_DIR]      (default: data)
It downloads the packages with `apt-get download` into a temporary folder, unpacks them with
`dpkg-deb -x`, and copies or converts the files, and each package's Debian copyright file to
data/licenses/PACKAGE.copyright. Nothing is installed.
"""
import hashlib
import os
import shutil
import subprocess
import sys
import tempfile

import numpy as np

OUT = os.path.abspath(sys.argv[1] if len(sys.argv) > 1 else "data")
PACKAGES = {
    "libcgal-demo": "usr/share/doc/libcgal-dev/data.tar.gz",  # CGAL's demo data (CC0)
    "libcgal-dev": "usr/share/doc/libcgal-dev/copyright",  # libcgal-demo's copyright file
    "mayavi2": "usr/lib/python3/dist-packages/mayavi/tests/data",  # VTK data (BSD)
    "mricron-data": "usr/share/mricron/templates",  # MRIcron templates (BSD-3-Clause)
    "opencv-doc": "usr/share/doc/opencv-doc/examples/viz/data",  # OpenCV samples (BSD-3-Clause)
}


def unpack(work):
    """Downloads and unpacks each package; returns {package: unpacked root}."""
    roots = {}
    for package in PACKAGES:
        subprocess.run(["apt-get", "download", package], cwd=work, check=True,
                       stdout=subprocess.DEVNULL)
        deb = next(f for f in os.listdir(work) if f.startswith(package + "_") and f.endswith(".deb"))
        root = os.path.join(work, package)
        subprocess.run(["dpkg-deb", "-x", os.path.join(work, deb), root], check=True)
        roots[package] = root
        print(f"{package}: {deb}")
    cgal = os.path.join(work, "cgal")
    os.makedirs(cgal)
    subprocess.run(["tar", "-xzf", os.path.join(roots["libcgal-demo"], PACKAGES["libcgal-demo"]),
                    "-C", cgal, "data/meshes/elephant.off", "data/meshes/ellipsoid.off",
                    "data/meshes/armadillo.off", "data/images/skull_2.9.inr"], check=True)
    roots["cgal"] = os.path.join(cgal, "data")
    return roots


def read_inrimage(path):
    """An INRIMAGE-4 file (CGAL's image format): a text header padded to a multiple of 256
    bytes and ending in '##}', then the samples, x fastest. Returns (array [x, y, z], spacing)."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"##}\n") + 4
    fields = dict(line.split("=", 1) for line in data[:end].decode("ascii").splitlines() if "=" in line)
    size = [int(fields[k]) for k in ("XDIM", "YDIM", "ZDIM")]
    if fields["TYPE"] != "float" or fields["PIXSIZE"] != "32 bits" or fields["CPU"] != "decm" \
            or fields.get("VDIM", "1") != "1":
        raise ValueError(f"{path}: only little-endian float32 scalars are converted here")
    samples = np.frombuffer(data[end:], dtype="<f4", count=size[0] * size[1] * size[2])
    spacing = [float(fields[k]) for k in ("VX", "VY", "VZ")]
    return samples.reshape(size[::-1]).transpose(2, 1, 0), spacing


def skull(roots):
    """CGAL's CT skull (64^3 float, the Mesh_3 examples' skull_2.9.inr, iso-value 2.9) as
    NIfTI-1, gzip-compressed, with its spacing as the qform and sform."""
    import nibabel as nib
    samples, spacing = read_inrimage(os.path.join(roots["cgal"], "images", "skull_2.9.inr"))
    image = nib.Nifti1Image(np.ascontiguousarray(samples), np.diag(spacing + [1.0]))
    image.header.set_xyzt_units("mm")
    image.set_qform(image.affine, code=1)
    image.set_sform(image.affine, code=1)
    nib.save(image, os.path.join(OUT, "volumes", "skull_64.nii.gz"))


def disk_flow(roots):
    """ParaView's and VTK's disk_out_ref (a CFD solution of the flow over a rotating disk in a
    chemical vapour deposition reactor, on 7472 hexahedra) resampled by VTK's
    vtkResampleToImage onto a 47 x 47 x 41 grid of spacing 0.25 above the disk (z from 0 to 10;
    points outside the reactor get V = 0), as VTK XML image data with the velocity V in float32,
    zlib-compressed, appended raw."""
    import vtk
    from vtk.util.numpy_support import numpy_to_vtk, vtk_to_numpy
    vtk.vtkSMPTools.SetBackend("Sequential")  # the same bits on every run
    reader = vtk.vtkExodusIIReader()
    reader.SetFileName(os.path.join(roots["mayavi2"], PACKAGES["mayavi2"], "disk_out_ref.ex2"))
    reader.UpdateInformation()
    reader.SetPointResultArrayStatus("V", 1)
    reader.Update()
    grid = reader.GetOutput().GetBlock(0).GetBlock(0)
    resample = vtk.vtkResampleToImage()
    resample.SetInputDataObject(grid)
    resample.SetSamplingDimensions(47, 47, 41)
    resample.UseInputBoundsOff()
    resample.SetSamplingBounds(-5.75, 5.75, -5.75, 5.75, 0.0, 10.0)
    resample.Update()
    image = resample.GetOutput()
    points = image.GetPointData()
    velocity = numpy_to_vtk(vtk_to_numpy(points.GetArray("V")).astype(np.float32), deep=True)
    velocity.SetName("V")
    for name in ("V", "ObjectId", "vtkValidPointMask", "vtkGhostType"):
        points.RemoveArray(name)
    points.AddArray(velocity)
    points.SetActiveVectors("V")
    writer = vtk.vtkXMLImageDataWriter()
    writer.SetFileName(os.path.join(OUT, "vectors", "disk_out_ref.vti"))
    writer.SetInputData(image)
    writer.SetCompressorTypeToZLib()
    writer.SetDataModeToAppended()
    writer.EncodeAppendedDataOff()
    if not writer.Write():
        raise RuntimeError("vtkXMLImageDataWriter failed")


def main():
    for folder in ("volumes", "meshes", "vectors", "licenses"):
        os.makedirs(os.path.join(OUT, folder), exist_ok=True)
    with tempfile.TemporaryDirectory() as work:
        roots = unpack(work)
        copies = {
            "volumes/colin27_brain.nii.gz": (roots["mricron-data"], PACKAGES["mricron-data"], "ch2bet.nii.gz"),
            "volumes/heart.vti": (roots["mayavi2"], "usr/share/doc/mayavi2/examples/mayavi/data", "heart.vti"),
            "meshes/elephant.off": (roots["cgal"], "meshes", "elephant.off"),
            "meshes/ellipsoid.off": (roots["cgal"], "meshes", "ellipsoid.off"),
            "meshes/armadillo.off": (roots["cgal"], "meshes", "armadillo.off"),
            "meshes/bunny_res3.ply": (roots["opencv-doc"], PACKAGES["opencv-doc"], "bunny.ply"),
        }
        for target, parts in copies.items():
            shutil.copyfile(os.path.join(*parts), os.path.join(OUT, target))
        skull(roots)
        disk_flow(roots)
        for package in ("libcgal-dev", "mayavi2", "mricron-data", "opencv-doc"):
            shutil.copyfile(os.path.join(roots[package], "usr/share/doc", package, "copyright"),
                            os.path.join(OUT, "licenses", package + ".copyright"))
    for folder in ("volumes", "meshes", "vectors", "licenses"):
        for name in sorted(os.listdir(os.path.join(OUT, folder))):
            path = os.path.join(OUT, folder, name)
            with open(path, "rb") as f:
                digest = hashlib.sha256(f.read()).hexdigest()
            print(f"{os.path.getsize(path):>9}  {digest[:16]}  {folder}/{name}")


if __name__ == "__main__":
    main()
