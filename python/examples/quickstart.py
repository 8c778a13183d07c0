import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import silodem

summary = silodem.run("tiny", out="tiny-run")  # what `silodem run tiny --out tiny-run` does
m = silodem.read_run("tiny-run").discharge      # M(t), discharge.csv
plt.plot(m["time_since_opening_s"], m["discharged_mass_kg"])
plt.xlabel("time since opening (s)"), plt.ylabel("discharged mass (kg)")
plt.savefig("m_of_t.png")
print("state hash", summary["state_hash"])
