scene: wrinkling
geometry: {cell_wavelengths: 1000000}
