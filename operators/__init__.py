"""Blender operators: thin ``bpy.types.Operator`` classes, each wrapping a public function of adapters/ (their CLASSES tuples)."""
