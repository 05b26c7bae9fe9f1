# The reach of one head. Under the unit-step ALiBi bias the slopes run 2^(-8h/H), so the one-head recipe's only head
# penalises each step by 1 and attends within a few cells, where the 4-head recipe's last head (slope 1/64) reaches
# across the whole map. The one-head chain fine-tuned to M=50 misses the 98.5 % action goal (98.497 % at its best,
# sweeps/archive/detour_1head_m50_lr.yaml) where the 4-head cell meets it (98.70 %), and one head scores lower unchanged at
# M=50 (sweeps/archive/detour_heads.yaml). The second point gives the one head a slope of 1/8 (attn_bias alibi_l1_far), at
# the fast goal's 19-minute budget; the first is the one-head recipe's M=15 run (detour_1head_sizes.yaml's), reused.
# The third, added after the second lost the hard cells, keeps slope 1 and mixes a far kernel into the head
# (attn_bias alibi_l1_mix: weight 0.999 exp(-d) + 0.001 exp(-d/64) at distance d).
# Chosen on the fast goal's validation maps at M=15 and unchanged on 200 validation maps at M=30 and M=50; the
# chain to M=30 and M=50 is for the point that wins.
# Run alone (the budget is minutes of both cores): spt sweep sweeps/archive/detour_1head_reach.yaml   (about 20 minutes)
train: {task: nav, map_size: 15, profile: cpu}
seeds: [0]
points:
  - {label: "one head, slope 1 (the detour_1head recipe)", recipe: detour_1head, budget_minutes: 19}
  - {label: "one head, slope 1/8", recipe: detour_1head, attn_bias: alibi_l1_far, budget_minutes: 19}
  - {label: "one head, slope 1 and a far kernel", recipe: detour_1head, attn_bias: alibi_l1_mix, budget_minutes: 19}
