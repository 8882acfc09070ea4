# Slotine-Li adaptive computed torque with its defaults (lam = the article's k1, kd = the article law's velocity gain).
controller: {kind: slotine_li}
