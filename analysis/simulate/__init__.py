"""The simulate stage: protocol arithmetic, the scene, the engine adapters, progress."""
