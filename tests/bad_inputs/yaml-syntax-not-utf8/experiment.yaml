seed: 1
name: ÿþú
