#!/usr/bin/python3
# VTK baselines for render_bench: vtkFixedPointVolumeRayCastMapper (VTK's CPU ray caster) or
# vtkGPUVolumeRayCastMapper (its GPU ray caster, ParaView's default; here on Mesa's llvmpipe
# OpenGL, the same CPU cores) on the same brickcast scene, timed like
# tools/bench/render_bench.cpp (one warm-up frame, then --frames frames, median = sorted[n/2]).
#
# Needs Debian packages: python3-vtk9 python3-numpy xvfb
#   apt-get install -y python3-vtk9 python3-numpy xvfb
# Run with /usr/bin/python3 (Debian's modules are not visible to other interpreters):
#   tools/bench/vtk_baseline.py [scenes/ml256.json] [--mapper fixed|gpu] [--frames 5] [--threads 2]
#                               [--json out.json] [--png out.png]
#
# Debian's VTK is built against X11/GLX (no OSMesa/EGL), so even an offscreen window needs an X
# server. If $DISPLAY is unset the script starts `Xvfb :N` itself and stops it at exit (or run it
# under `xvfb-run -a`, which sets $DISPLAY). The mapper ray-casts on the CPU; X/GL only shows the
# resulting image, which is a small, fixed part of each frame.
#
# Differences from brickcast that are VTK's, not this script's: VTK's early ray termination
# threshold is fixed (not render.tau), and its samples are not aligned to t = k*dt from the eye.
# FixedPoint steps in 15-bit fixed-point positions with 8-bit-index colour/opacity tables. The
# GPU mapper starts each ray at its entry into the volume's box (jittering off here), steps
# SampleDistance in world units, interpolates the uint8 texture in the GL sampler (llvmpipe:
# 8-bit filter weights) and looks colour and opacity up in 1D textures of the transfer function
# (linear between texels); neither composites in brickcast's exact float order.
# Opacity correction matches contract §2: ScalarOpacityUnitDistance = 1 voxel (reference_distance).
import argparse
import atexit
import json
import os
import shutil
import signal
import subprocess
import sys
import time

import numpy as np

REPO = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))


def start_xvfb():
    """Start Xvfb on a free display, set $DISPLAY, stop it at exit."""
    if shutil.which("Xvfb") is None:
        sys.exit("vtk_baseline: error: no $DISPLAY and no Xvfb; install it with "
                 "`apt-get install -y xvfb`, or run under `xvfb-run -a`")
    for n in range(99, 200):
        if os.path.exists(f"/tmp/.X{n}-lock") or os.path.exists(f"/tmp/.X11-unix/X{n}"):
            continue
        proc = subprocess.Popen(["Xvfb", f":{n}", "-screen", "0", "1280x1024x24", "-nolisten", "tcp"],
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
        for _ in range(100):  # up to 5 s for the socket to appear
            if proc.poll() is not None:
                break
            if os.path.exists(f"/tmp/.X11-unix/X{n}"):
                def stop(p=proc):
                    if p.poll() is None:
                        p.send_signal(signal.SIGTERM)
                        try:
                            p.wait(5)
                        except subprocess.TimeoutExpired:
                            p.kill()
                atexit.register(stop)
                os.environ["DISPLAY"] = f":{n}"
                return
            time.sleep(0.05)
        if proc.poll() is None:
            proc.kill()
    sys.exit("vtk_baseline: error: could not start Xvfb; run under `xvfb-run -a` instead")


def marschner_lobb(dims):
    """contract §9, stored as uint8 round(255 f); returned indexed [k, j, i] (x fastest, as VTK wants)."""
    nx, ny, nz = dims
    x = -1.0 + 2.0 * np.arange(nx) / (nx - 1)
    y = -1.0 + 2.0 * np.arange(ny) / (ny - 1)
    z = -1.0 + 2.0 * np.arange(nz) / (nz - 1)
    r = np.sqrt(x[None, :] ** 2 + y[:, None] ** 2)                                 # [j, i]
    ring = 0.25 * (1.0 + np.cos(2.0 * np.pi * 6.0 * np.cos(np.pi * r / 2.0)))     # [j, i]
    f = (1.0 - np.sin(np.pi * z / 2.0))[:, None, None] + ring[None, :, :]          # [k, j, i]
    f /= 2.5
    return np.clip(np.rint(255.0 * f), 0, 255).astype(np.uint8)


def main():
    ap = argparse.ArgumentParser(description="VTK FixedPoint ray-cast baseline for a brickcast scene")
    ap.add_argument("scene", nargs="?", default=os.path.join(REPO, "scenes", "ml256.json"))
    ap.add_argument("--frames", type=int, default=5, help="timed frames (after one warm-up)")
    ap.add_argument("--threads", type=int, default=2)
    ap.add_argument("--json", help="write the figures as JSON")
    ap.add_argument("--png", help="save the last frame as PNG")
    # One mapper a process: with the FixedPoint window still open, the GPU mapper took 3.3x as
    # long (845 against 257 ms on ml256), so tools/bench/renderers.sh runs each on its own.
    ap.add_argument("--mapper", choices=["fixed", "gpu"], default="fixed",
                    help="vtkFixedPointVolumeRayCastMapper (default) or vtkGPUVolumeRayCastMapper")
    args = ap.parse_args()
    if args.frames < 1 or args.threads < 1:
        sys.exit("vtk_baseline: error: --frames and --threads must be >= 1")

    with open(args.scene) as fh:
        scene = json.load(fh)
    vol, tf, cam, img = scene["volume"], scene["transfer_function"], scene["camera"], scene["image"]
    step = float(scene.get("render", {}).get("step", 1.0))
    if vol.get("procedural") != "marschner-lobb" or vol.get("type", "uint8") != "uint8":
        sys.exit("vtk_baseline: error: only procedural marschner-lobb uint8 volumes are supported")
    if cam.get("projection", "orthographic") != "orthographic":
        sys.exit("vtk_baseline: error: only orthographic cameras are supported")
    dims = [int(d) for d in vol["dims"]]

    if not os.environ.get("DISPLAY"):
        start_xvfb()

    import vtk
    from vtk.util import numpy_support

    vtk.vtkObject.GlobalWarningDisplayOff()
    vtk.vtkMultiThreader.SetGlobalMaximumNumberOfThreads(args.threads)
    vtk.vtkMultiThreader.SetGlobalDefaultNumberOfThreads(args.threads)

    data = marschner_lobb(dims)
    image = vtk.vtkImageData()
    image.SetDimensions(*dims)
    image.SetSpacing(1.0, 1.0, 1.0)
    image.SetOrigin(0.0, 0.0, 0.0)
    arr = numpy_support.numpy_to_vtk(data.ravel(), deep=True, array_type=vtk.VTK_UNSIGNED_CHAR)
    arr.SetName("f")
    image.GetPointData().SetScalars(arr)

    ctf = vtk.vtkColorTransferFunction()
    otf = vtk.vtkPiecewiseFunction()
    for s, r, g, b, a in tf["points"]:
        ctf.AddRGBPoint(s * 255.0, r, g, b)
        otf.AddPoint(s * 255.0, a)
    ctf.ClampingOn()
    otf.ClampingOn()

    prop = vtk.vtkVolumeProperty()
    prop.SetColor(ctf)
    prop.SetScalarOpacity(otf)
    prop.SetScalarOpacityUnitDistance(1.0)  # a(s) is per voxel (contract §2, spacing 1)
    prop.SetInterpolationTypeToLinear()
    prop.ShadeOff()
    prop.IndependentComponentsOn()

    def make_window(mapper):
        volume = vtk.vtkVolume()
        volume.SetMapper(mapper)
        volume.SetProperty(prop)
        ren = vtk.vtkRenderer()
        ren.AddVolume(volume)
        ren.SetBackground(*[float(c) for c in img.get("background", [0, 0, 0])][:3])
        camera = ren.GetActiveCamera()
        camera.ParallelProjectionOn()
        camera.SetPosition(*cam["eye"])
        camera.SetFocalPoint(*cam["target"])
        camera.SetViewUp(*cam["up"])
        camera.SetParallelScale(float(cam["height"]) / 2.0)
        win = vtk.vtkRenderWindow()
        win.SetOffScreenRendering(1)
        win.SetSize(int(img["width"]), int(img["height"]))
        win.SetMultiSamples(0)
        win.AddRenderer(ren)
        ren.ResetCameraClippingRange()  # near/far planes around the volume's bounds (keeps the view)
        return win

    def time_frames(frame):
        frame()  # warm-up: builds the tables, the window, the GL textures (the GPU mapper's volume)
        ms = []
        for _ in range(args.frames):
            t0 = time.perf_counter()
            frame()
            ms.append((time.perf_counter() - t0) * 1e3)
        ms.sort()
        return ms

    def configure(mapper):
        # Both mappers: the scene's step, one ray per pixel, nothing adapted to the frame rate.
        mapper.SetInputData(image)
        mapper.SetBlendModeToComposite()
        mapper.AutoAdjustSampleDistancesOff()
        mapper.LockSampleDistanceToInputSpacingOff()
        mapper.SetSampleDistance(step)
        mapper.SetImageSampleDistance(1.0)
        mapper.SetMinimumImageSampleDistance(1.0)
        mapper.SetMaximumImageSampleDistance(1.0)

    results = {}
    wins = {}
    if args.mapper == "fixed":
        mapper = vtk.vtkFixedPointVolumeRayCastMapper()
        configure(mapper)
        mapper.SetInteractiveSampleDistance(step)
        mapper.IntermixIntersectingGeometryOff()
        mapper.SetNumberOfThreads(args.threads)
        win = make_window(mapper)

        def fixed_frame():
            # The FixedPoint mapper ray-casts on every Render() anyway (checked: same time without
            # this); Modified() just makes sure nothing is reused.
            mapper.Modified()
            win.Render()

        ms = time_frames(fixed_frame)
        threads = mapper.GetNumberOfThreads()
        median = ms[len(ms) // 2]
        print(f"vtk_fixed_point  {vtk.vtkVersion.GetVTKVersion()} CPU, {threads} threads, "
              f"{img['width']}x{img['height']}, step {step}  median {median:8.1f} ms/frame  "
              f"(min {ms[0]:.1f}, max {ms[-1]:.1f})")
        if median < 1.0:
            print("vtk_baseline: warning: frames under 1 ms; the mapper may not be re-casting", file=sys.stderr)
        results["vtk_fixed_point"] = {"median_ms": median, "ms": ms, "threads": threads}
        wins["vtk_fixed_point"] = win

    if args.mapper == "gpu":
        # VTK's GPU ray caster (what ParaView uses by default), here on whatever OpenGL the X
        # server offers: Mesa's llvmpipe under Xvfb, i.e. the same CPU cores. The volume texture
        # is uploaded once (warm-up); each Render() then re-casts every ray, and WaitForCompletion
        # (glFinish) makes the time the frame's, not the time to queue it.
        gpu = vtk.vtkGPUVolumeRayCastMapper()
        configure(gpu)
        gpu.SetUseJittering(0)
        gwin = make_window(gpu)

        def gpu_frame():
            gwin.Render()
            gwin.WaitForCompletion()

        ms = time_frames(gpu_frame)
        median = ms[len(ms) // 2]
        renderer_name = gwin.ReportCapabilities().split("OpenGL renderer string:")[-1].splitlines()[0].strip()
        print(f"vtk_gpu          {vtk.vtkVersion.GetVTKVersion()} OpenGL on {renderer_name}, "
              f"{img['width']}x{img['height']}, step {step}  median {median:8.1f} ms/frame  "
              f"(min {ms[0]:.1f}, max {ms[-1]:.1f})")
        results["vtk_gpu"] = {"median_ms": median, "ms": ms, "gl_renderer": renderer_name}
        wins["vtk_gpu"] = gwin

    if args.png:
        w2i = vtk.vtkWindowToImageFilter()
        w2i.SetInput(next(iter(wins.values())))
        w2i.ReadFrontBufferOff()
        w2i.Update()
        png = vtk.vtkPNGWriter()
        png.SetFileName(args.png)
        png.SetInputConnection(w2i.GetOutputPort())
        png.Write()

    if args.json:
        with open(args.json, "w") as fh:
            json.dump(results, fh, indent=2)
            fh.write("\n")
    for w in wins.values():
        w.Finalize()
    return 0


if __name__ == "__main__":
    sys.exit(main())
