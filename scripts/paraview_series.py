"""A picture of a picgas time series made by ParaView itself (pvpython, no GUI): the cells'
density over x at several times of the series, from its XDMF file.

  xvfb-run -a pvpython scripts/paraview_series.py SERIES.xdmf OUT.png

(xvfb-run: an X server for the off-screen render where there is no display; Debian's xvfb.)
"""
import sys

from paraview.simple import CreateView, ExtractBlock, ForceTime, PlotOverLine, SaveScreenshot, Show, XDMFReader

xdmf, png = sys.argv[1], sys.argv[2]
reader = XDMFReader(FileNames=[xdmf])
reader.UpdatePipelineInformation()
times = list(reader.TimestepValues)
cells = ExtractBlock(Input=reader)
cells.Selectors = ["/Root/cells"]
view = CreateView("XYChartView")
view.ViewSize = [1000, 500]
view.ChartTitle = "picgas series in ParaView: cell density over x"
view.LeftAxisTitle = "rho"
view.BottomAxisTitle = "x"
view.LeftAxisLogScale = 1
picked = [times[i] for i in sorted({0, len(times) // 3, 2 * len(times) // 3, len(times) - 1})]
colors = [[0.0, 0.0, 0.0], [0.12, 0.47, 0.71], [1.0, 0.5, 0.05], [0.84, 0.15, 0.16]]
for k, t in enumerate(picked):
    line = PlotOverLine(Input=cells)
    line.Point1 = [0.0, 1e-6, 1e-6]
    line.Point2 = [1.0, 1e-6, 1e-6]
    line.Resolution = 2000
    line.UpdatePipeline(t)
    shown = Show(ForceTime(Input=line, IgnorePipelineTime=1, ForcedTime=t), view)
    shown.SeriesVisibility = ["rho"]
    shown.SeriesLabel = ["rho", "t = %.4g" % t]
    shown.SeriesColor = ["rho"] + [str(c) for c in colors[k % len(colors)]]
SaveScreenshot(png, view, ImageResolution=[1000, 500])
print("wrote", png, "times", picked)
