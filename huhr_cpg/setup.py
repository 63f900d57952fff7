from setuptools import find_packages, setup

package_name = 'huhr_cpg'

setup(
    name=package_name,
    version='0.1.0',
    packages=find_packages(exclude=['test']),
    data_files=[
        ('share/ament_index/resource_index/packages', ['resource/' + package_name]),
        ('share/' + package_name, ['package.xml']),
    ],
    install_requires=['setuptools'],
    zip_safe=True,
    maintainer='HUHR maintainers',
    maintainer_email='huhr-maintainers@example.com',
    description='HUHR locomotion control',
    license='Apache-2.0',
    extras_require={'test': ['pytest']},
    entry_points={
        'console_scripts': [
            'cpg_node = huhr_cpg.cpg_node:main',
            'hip_pd_node = huhr_cpg.hip_pd_node:main',
            'mode_switcher_node = huhr_cpg.mode_switcher_node:main',
        ],
    },
)
