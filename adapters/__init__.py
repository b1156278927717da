"""The Blender adapter layer: bpy data read into core types, core results written back to the scene.

Each module has one job; the operators (operators/) and the command line (cli/) call its public functions.
"""
