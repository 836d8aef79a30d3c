"""data_synth: procedural HDR environment maps and OpenEXR I/O.

- :mod:`data_synth.exr`     read/write/validate equirect OpenEXR maps
- :mod:`data_synth.scenes`  the procedural scene kinds (``SCENE_KINDS``)
- :mod:`data_synth.render`  shared rendering helpers of the scenes (light layers and their power shares,
                            colour, skies, rooms, small sources)
- :mod:`data_synth.noise`   seeded value noise, power-law fractal noise and the textures made from it
- :mod:`data_synth.preview` tone-mapped previews and the contact sheet
"""

__version__ = "0.1.0"
