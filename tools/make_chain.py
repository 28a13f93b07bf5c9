"""Writes examples/vehicles/chain60.toml: a linear chain of 60 masses (the
accuracy catalogue's large linear case, docs/accuracy.md).

Run from the repository root: python3 tools/make_chain.py
"""

N = 60  # masses
MASS_KG = 10.0
LINK = 'element = { kind = "kelvin_voigt", stiffness_n_per_m = 100000.0, damping_n_s_per_m = 20.0 }'
GROUND = 'element = { kind = "kelvin_voigt", stiffness_n_per_m = 400000.0, damping_n_s_per_m = 200.0 }'


def main():
    lines = [
        "# A linear chain of 60 masses (10 kg each) on springs and dampers",
        "# (100 kN/m, 20 N s/m), the lowest one on the ground through a 400 kN/m",
        "# contact: the accuracy catalogue's large linear case (docs/accuracy.md).",
        "# Modes from about 0.4 Hz to 32 Hz. Illustrative values; written by",
        "# tools/make_chain.py.",
        "[vehicle]",
        'name = "chain60"',
        'description = "linear chain of 60 masses, base-excited"',
        'source = "illustrative (ridelab accuracy catalogue, docs/accuracy.md)"',
        "",
    ]
    for i in range(N):
        lines += ["[[body]]", f'name = "m{i:02d}"', f"mass_kg = {MASS_KG}",
                  f'dofs = {{ z = "z{i:02d}" }}', 'source = "illustrative"', ""]
    for i in range(1, N):
        lines += ["[[connection]]", f'name = "k{i:02d}"', f'upper = {{ body = "m{i:02d}" }}',
                  f'lower = {{ body = "m{i - 1:02d}" }}', LINK, 'source = "illustrative"', ""]
    lines += ["[[connection]]", 'name = "ground"', 'upper = { body = "m00" }',
              'lower = { track = "left", x_m = 0.0 }', GROUND, 'source = "illustrative"', ""]
    lines += ["[[response]]", 'name = "top_heave"', f'dof = "z{N - 1:02d}"', 'weighting = "Wk"', "",
              "[[response]]", 'name = "middle_heave"', f'dof = "z{N // 2:02d}"', "",
              "[terrain.default]", 'kind = "iso8608"', 'class = "C"', ""]
    with open("examples/vehicles/chain60.toml", "w") as f:
        f.write("\n".join(lines))


if __name__ == "__main__":
    main()
