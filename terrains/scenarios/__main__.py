from terrains.scenarios import write_all

for p in write_all():
    print(p)
