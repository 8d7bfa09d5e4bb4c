scene: cuboid
lce: {T_NI: 20}
temperature: {reference: 30, final: 10, steps: 2}
