#!/usr/bin/python3
# SPDX-License-Identifier: LGPL-2.1-or-later
"""The VTK side of `render-bench peer`: renders the scene volraysrc rendered with
vtkGPUVolumeRayCastMapper and vtkFixedPointVolumeRayCastMapper, times them and
compares their images with volraysrc's.

Input: --params FILE, the JSON render-bench peer writes (peer_bench.cpp,
write_case_params): the voxels as a raw little-endian float32 file (x fastest)
with the world spacing and origin of volraysrc's box, the 256-entry RGBA
transfer function over the value window, the step and the opacity unit
distance in world units, the Blinn-Phong constants, the camera, the frame size,
the repetitions and the mappers.

How volraysrc's scene maps onto VTK's (render/ is the reference):
  - Box: volraysrc's texture spans its box, so voxel i's centre lies at
    -half + (i + 0.5) voxel; that is the image data's origin and spacing.  VTK
    renders between the outer voxel centres only (half a voxel less per side).
  - Transfer function: entry i of the table is value low + i/255 (high - low);
    volraysrc interpolates linearly between entries and clamps outside the
    window, as VTK's piecewise functions with those 256 points do.
  - Opacity: the table's alpha is per unit length of the smallest voxel side,
    corrected to 1 - (1 - a)^(step / unit) - VTK's scalar opacity unit distance.
  - Step: SampleDistance in world units, ImageSampleDistance 1, automatic
    adjustment off, no jitter.
  - Shading: rgb (ka + kd |n.l|) + ks |n.h|^p with a headlight (two-sided
    lighting, white light of intensity 1, ambient colour white too), the
    formula of VTK's GPU headlight shader and of the fixed-point mapper's
    shading tables (vtkEncodedGradientShader).
  - Camera: position, focal point, view-up and vertical view angle as
    render/scene.cpp's camera_frame computes them; perspective projection.

Output: FILE results lines (read by peer_bench.cpp):
  result MAPPER MEDIAN_SECONDS PSNR_DB NONBLANK_FRACTION MEDIAN_CPU_SECONDS
  reference NONBLANK_FRACTION
  info TEXT
and PNGs OUT_PREFIX-MAPPER.png and OUT_PREFIX-side.png (volraysrc, then each
mapper, left to right).  PSNR: 10 log10(255^2 / MSE) over the RGB channels,
as render-bench computes it.  CPU seconds: the process's CPU time per render
(all threads), which other load on the machine moves less than wall time.
"""

import argparse
import json
import statistics
import sys
import time

import numpy as np

# The OpenGL2 modules register the implementations of the abstract classes.
import vtkmodules.vtkRenderingOpenGL2  # noqa: F401
import vtkmodules.vtkRenderingVolumeOpenGL2  # noqa: F401
from vtkmodules.util.numpy_support import numpy_to_vtk, vtk_to_numpy
from vtkmodules.vtkCommonCore import vtkVersion
from vtkmodules.vtkCommonDataModel import vtkImageData, vtkPiecewiseFunction
from vtkmodules.vtkIOImage import vtkPNGWriter
from vtkmodules.vtkRenderingCore import (vtkColorTransferFunction, vtkLight, vtkRenderer, vtkRenderWindow,
                                         vtkVolume, vtkVolumeProperty, vtkWindowToImageFilter)
from vtkmodules.vtkRenderingVolume import vtkFixedPointVolumeRayCastMapper, vtkGPUVolumeRayCastMapper

MAPPERS = {"gpu": vtkGPUVolumeRayCastMapper, "fixed": vtkFixedPointVolumeRayCastMapper}


def make_image(p):
    v = p["volume"]
    nx, ny, nz = v["nx"], v["ny"], v["nz"]
    voxels = np.fromfile(v["raw"], dtype="<f4")
    if voxels.size != nx * ny * nz:
        raise SystemExit(f"vtk_peer.py: {v['raw']}: {voxels.size} values, expected {nx * ny * nz}")
    img = vtkImageData()
    img.SetDimensions(nx, ny, nz)
    img.SetSpacing(*v["spacing"])
    img.SetOrigin(*v["origin"])
    arr = numpy_to_vtk(voxels, deep=True)
    arr.SetName("values")
    img.GetPointData().SetScalars(arr)
    return img


def make_property(p):
    low, high = p["window"]
    ctf, otf = vtkColorTransferFunction(), vtkPiecewiseFunction()
    table = p["tf"]
    for i, (r, g, b, a) in enumerate(table):
        x = low + (high - low) * i / (len(table) - 1)
        ctf.AddRGBPoint(x, r, g, b)
        otf.AddPoint(x, a)
    ctf.ClampingOn()
    otf.ClampingOn()
    prop = vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(p["unit_distance"])
    prop.SetInterpolationTypeToLinear()
    if p["shading"]:
        prop.ShadeOn()
        prop.SetAmbient(p["ambient"])
        prop.SetDiffuse(p["diffuse"])
        prop.SetSpecular(p["specular"])
        prop.SetSpecularPower(p["specular_power"])
    else:
        prop.ShadeOff()
    return prop


def make_mapper(name, p, img):
    m = MAPPERS[name]()
    m.SetInputData(img)
    m.SetBlendModeToComposite()
    m.SetAutoAdjustSampleDistances(0)
    m.SetLockSampleDistanceToInputSpacing(0)
    m.SetSampleDistance(p["step_world"])
    m.SetImageSampleDistance(1.0)
    if name == "gpu":
        m.SetUseJittering(0)
    else:
        m.SetInteractiveSampleDistance(p["step_world"])
        m.SetMinimumImageSampleDistance(1.0)
        m.SetMaximumImageSampleDistance(1.0)
        if p["threads"] > 0:
            m.SetNumberOfThreads(p["threads"])
    return m


def render_window(p, volume):
    ren = vtkRenderer()
    ren.SetBackground(0.0, 0.0, 0.0)
    ren.SetTwoSidedLighting(1)
    ren.AutomaticLightCreationOff()
    light = vtkLight()
    light.SetLightTypeToHeadlight()
    light.SetIntensity(1.0)
    light.SetColor(1.0, 1.0, 1.0)  # diffuse and specular
    # The GPU mapper's headlight shader ignores the light's ambient colour; the
    # fixed-point mapper's shading tables multiply ka by it, and vtkLight's
    # default is black.
    light.SetAmbientColor(1.0, 1.0, 1.0)
    ren.AddLight(light)
    ren.AddVolume(volume)
    cam = ren.GetActiveCamera()
    c = p["camera"]
    cam.SetFocalPoint(*c["focal_point"])
    cam.SetPosition(*c["position"])
    cam.SetViewUp(*c["view_up"])
    cam.SetViewAngle(c["view_angle"])
    cam.ParallelProjectionOff()
    ren.ResetCameraClippingRange()
    win = vtkRenderWindow()
    win.SetOffScreenRendering(1)
    win.SetMultiSamples(0)
    win.SetSize(p["width"], p["height"])
    win.AddRenderer(ren)
    return win


def grab(win, w, h):
    f = vtkWindowToImageFilter()
    f.SetInput(win)
    f.SetInputBufferTypeToRGB()
    f.ReadFrontBufferOff()
    f.ShouldRerenderOff()
    f.Update()
    rgb = vtk_to_numpy(f.GetOutput().GetPointData().GetScalars()).reshape(h, w, 3)
    return np.ascontiguousarray(rgb[::-1])  # VTK's rows run bottom to top


def write_png(path, rgb):
    h, w, _ = rgb.shape
    img = vtkImageData()
    img.SetDimensions(w, h, 1)
    arr = numpy_to_vtk(np.ascontiguousarray(rgb[::-1]).reshape(-1, 3), deep=True)
    img.GetPointData().SetScalars(arr)
    wr = vtkPNGWriter()
    wr.SetFileName(path)
    wr.SetInputData(img)
    wr.Write()


def psnr(a, b):
    d = a.astype(np.float64) - b.astype(np.float64)
    mse = float(np.mean(d * d))
    return float("inf") if mse == 0 else 10.0 * np.log10(255.0 * 255.0 / mse)


def nonblank(rgb):
    """Share of pixels visibly off the black background."""
    return float(np.mean(rgb.max(axis=2) > 8))


def opengl_renderer(win):
    for line in win.ReportCapabilities().splitlines():
        if "renderer string" in line:
            return line.split(":", 1)[1].strip()
    return "unknown"


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--params", required=True, help="JSON written by render-bench peer")
    args = ap.parse_args()
    with open(args.params) as f:
        p = json.load(f)
    w, h = p["width"], p["height"]
    ref = np.fromfile(p["reference_rgba"], dtype=np.uint8)
    if ref.size != w * h * 4:
        raise SystemExit(f"vtk_peer.py: {p['reference_rgba']}: {ref.size} bytes, expected {w * h * 4}")
    ref = ref.reshape(h, w, 4)[:, :, :3]
    img, prop = make_image(p), make_property(p)
    lines = [f"info VTK {vtkVersion.GetVTKVersion()}", f"reference {nonblank(ref):.4f}"]
    panels = [ref]
    for name in p["mappers"]:
        if name not in MAPPERS:
            raise SystemExit(f"vtk_peer.py: unknown mapper {name} (gpu, fixed)")
        mapper = make_mapper(name, p, img)
        volume = vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)
        win = render_window(p, volume)
        for _ in range(max(p["warmup"], 1)):  # shader compilation, upload, gradients
            win.Render()
        times, cpu = [], []
        for _ in range(p["repeat"]):
            t0, c0 = time.perf_counter(), time.process_time()  # process CPU: every thread
            win.Render()
            win.WaitForCompletion()
            times.append(time.perf_counter() - t0)
            cpu.append(time.process_time() - c0)
        rgb = grab(win, w, h)
        write_png(f"{p['out_prefix']}-{name}.png", rgb)
        panels.append(rgb)
        lines.append(f"result {name} {statistics.median(times):.6f} {psnr(ref, rgb):.3f} {nonblank(rgb):.4f} "
                     f"{statistics.median(cpu):.6f}")
        if name == "gpu":
            lines.append(f"info VTK's OpenGL renderer: {opengl_renderer(win)}")
        else:
            lines.append(f"info vtkFixedPointVolumeRayCastMapper threads: {mapper.GetNumberOfThreads()}")
        win.Finalize()
    gap = np.full((h, 4, 3), 255, dtype=np.uint8)
    side = [panels[0]]
    for panel in panels[1:]:
        side += [gap, panel]
    write_png(f"{p['out_prefix']}-side.png", np.concatenate(side, axis=1))
    with open(p["results"], "w") as f:
        f.write("\n".join(lines) + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
