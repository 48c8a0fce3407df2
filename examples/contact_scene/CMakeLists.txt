bpcm_example(contact_scene)
