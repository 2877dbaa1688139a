# Tools users run beside the emulator. plot-run is a Python script (nothing to build):
#   tools/plot-run run.csv --cars 1,50,100 --out run.png
add_subdirectory(virtual-stand)
add_subdirectory(lcm-probe)
add_subdirectory(lcmlog)
add_subdirectory(candecode)
