scene: cubiod
