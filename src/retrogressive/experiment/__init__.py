"""Analysis of experiments (§2): space–time plots and speeds from overhead video (fig. 4), profilometer
scans averaged in the moving frame (fig. 5), and synthetic known-answer data made from a simulation.

* :mod:`.frames` — streaming frame readers (a video through ffmpeg, or a folder of images);
* :mod:`.spacetime` — the space–time image, the failure-front line and the surface streaks;
* :mod:`.scans` — profilometer scans h(x, t) from netCDF or CSV, and writing them;
* :mod:`.profiles` — moving-frame alignment and averaging, thickness drop, transition length;
* :mod:`.synthesize` — an overhead movie and a profilometer series from a simulation.

Everything is SI inside (metres, seconds, m/s); pixels only where an image is concerned.
"""
