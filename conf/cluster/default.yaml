object_k: 7
effect_k: 5
