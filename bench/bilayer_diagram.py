"""Shape diagram of paper Fig. 6 and curvature vs plate size from an `lce sweep` directory.

    lce sweep cases/bilayer.yaml --param geometry.aspect_ratio --values 0.5,1,2 \
        --param geometry.length --values 0.5mm,0.75mm,1mm,1.5mm,2mm,3mm --workers 2 \
        -o out/bilayer_sweep --set output.xdmf=false --set output.plots=false --quiet
    python bench/bilayer_diagram.py out/bilayer_sweep
"""

import sys

from lce_cli.post.bilayer import curvature_vs_size, read_sweep, shape_diagram, transition_size

if __name__ == "__main__":
    sweep = sys.argv[1] if len(sys.argv) > 1 else "out/bilayer_sweep"
    print(shape_diagram(sweep))
    print(curvature_vs_size(sweep))
    records = read_sweep(sweep)
    for T in (70.0, 80.0):
        for ratio in sorted({round(r["aspect_ratio"], 6) for r in records}):
            interior = transition_size(records, T, ratio)
            whole = transition_size(records, T, ratio, measure="perpendicular_fraction_overall")
            print(f"L/W = {ratio:g}, {T:g} degC: minor curvature at half its natural value at "
                  f"L = {interior * 1e3:.2f} mm (interior mean), {whole * 1e3:.2f} mm (whole "
                  f"plate)")
