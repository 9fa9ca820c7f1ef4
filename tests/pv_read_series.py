"""Run with ParaView's pvpython: reads an XDMF file of a picgas series with ParaView's own XDMF
reader and prints, as JSON, the time steps and, at each, the cell and particle blocks' sizes and
arrays (tests/test_series.py compares them with the HDF5 file).

  pvpython tests/pv_read_series.py FILE.xdmf
"""
import json
import sys

from paraview import servermanager
from paraview.simple import XDMFReader
from vtk.util.numpy_support import vtk_to_numpy

reader = XDMFReader(FileNames=[sys.argv[1]])
reader.UpdatePipelineInformation()
out = {"times": [float(t) for t in reader.TimestepValues], "steps": []}
for t in out["times"]:
    reader.UpdatePipeline(t)
    data = servermanager.Fetch(reader)
    step = {}
    # the cells and the particles as two blocks; a series without particles (lagrange) as the grid
    blocks = [(data.GetBlock(b), data.GetMetaData(b).Get(data.NAME())) for b in range(data.GetNumberOfBlocks())] \
        if data.IsA("vtkMultiBlockDataSet") else [(data, "cells")]
    for blk, name in blocks:
        arrays = blk.GetCellData() if name == "cells" else blk.GetPointData()
        step[name] = {"cells": blk.GetNumberOfCells(), "points": blk.GetNumberOfPoints(),
                      "arrays": {arrays.GetArrayName(i): vtk_to_numpy(arrays.GetArray(i)).tolist()
                                 for i in range(arrays.GetNumberOfArrays())}}
        if name == "particles":
            step[name]["x"] = vtk_to_numpy(blk.GetPoints().GetData())[:, 0].tolist()
    out["steps"].append(step)
print(json.dumps(out))
