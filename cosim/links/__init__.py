"""The Service-link coupling modules: the interface physics between two models.

* :mod:`.rail_fastener_sleeper`: paper §2.2, the DEM sleeper's kinematics to the LIGGGHTS mesh and the
  ballast reaction back;
* :mod:`.particle_block`: paper §2.3 (Eq. 4), DEM particle groups against the lumped ballast blocks;
* :mod:`.fdm_anchors`: the track's anchor springs against FDM sleeper and subgrade patches;
* :mod:`.fdm_sleeper_bottom`: lateral ballast and the DEM reaction on an FDM sleeper's bottom strips.
"""
